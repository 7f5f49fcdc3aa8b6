#pragma once
// Temporal smoothing of per-frame predictions. Consecutive frames of a
// sequence are not independent (a robot walks from room to room), so the
// class of frame t is estimated from the classifier's scores of frames <= t
// and a model of room changes learnt from the training sequence:
//
//   transitionMatrix / initialDistribution  the Markov chain of the training labels
//   scoresToDistribution                    a classifier's scores as an emission distribution
//   OnlineSmoother                          the causal filter, one frame at a time
//   smoothSequence                          the same filter over a whole PredictionSet
//   frameOrder / resetsAtGaps               frame order and filter restarts from timestamps
//
// Every function is deterministic (plain double loops in a fixed order), and
// the filter is causal: the output for frame t depends on frames <= t only,
// so the `smooth` stage (offline, row by row) and `localize --smooth` (online,
// frame by frame) give the same labels and scores. Bad arguments throw
// semloc::Error.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "semloc/matrix.hpp"

namespace semloc {

/// Row-stochastic C x C matrix (row-major, row = from, column = to) of the
/// transitions of a labelled sequence: cell (i, j) = count of consecutive
/// pairs (labels[t-1], labels[t]) = (i, j) plus `prior` (Dirichlet/Laplace
/// smoothing), each row divided by its sum. A row with no mass (a class never
/// left in the sequence while prior = 0) is uniform. A label < 0 (unlabelled)
/// breaks the chain: no pair across it. Throws when n_classes < 1, prior < 0
/// or not finite, or a label >= n_classes.
std::vector<double> transitionMatrix(const std::vector<std::int32_t>& labels, int n_classes, double prior);

/// Class frequencies of the labels >= 0 plus `prior`, divided by their sum
/// (uniform when there is no mass). Same argument checks as transitionMatrix.
std::vector<double> initialDistribution(const std::vector<std::int32_t>& labels, int n_classes, double prior);

/// A classifier's C scores as a probability distribution: "probability" and
/// "neighbour_fraction" are taken as they are, "votes" are divided by their
/// sum (all zero: uniform); then every value becomes max(value, floor) and the
/// whole is renormalized, so no class is ever impossible (with floor = 0 an
/// all-zero distribution becomes uniform). Throws on an unknown score_kind, a
/// negative or non-finite score, C < 1 or a floor outside [0, 1).
std::vector<double> scoresToDistribution(const float* scores, int C, const std::string& score_kind, double floor);

struct SmoothOptions {
  double prior = 1.0;   // transitionMatrix / initialDistribution pseudo-count (recorded; the smoother gets them built)
  double floor = 0.01;  // emission floor of scoresToDistribution, in [0, 1/C)
  int window = 5;       // "window": frames in the majority vote (>= 1)
};

struct SmoothStep {
  std::int32_t label = -1;
  std::vector<float> scores;  // C values
};

/// The one temporal filter, fed one frame at a time in frame order.
///
///  "hmm"     causal forward filter of the hidden Markov model (transition A,
///            initial pi, emission e_t = scoresToDistribution(scores, floor)):
///              alpha_0 ∝ pi ⊙ e_0,  alpha_t ∝ (Aᵀ alpha_{t-1}) ⊙ e_t,
///            normalized every step (double). Frame t uses frames <= t only
///            (filtering, not Viterbi nor forward-backward smoothing).
///            label = argmax alpha_t (ties: lowest index); scores = alpha_t as
///            float. Should alpha_t vanish (possible only with floor = 0 and a
///            transition matrix with zeros), the filter restarts at frame t:
///            alpha_t ∝ pi ⊙ e_t, else e_t.
///  "window"  majority of the raw labels of the last `window` frames,
///            this one included (fewer right after a reset); ties go to the
///            tied label seen most recently; scores = each class's vote
///            fraction. Raw labels must be in [0, C).
///  "none"    raw label and scores copied.
///
/// reset() forgets the past: the next step is treated as frame 0 (used at a
/// time gap and at the start of a sequence).
class OnlineSmoother {
 public:
  /// transition: C*C row-major (row = from), each row summing to 1 (within
  /// 1e-6); initial: C values summing to 1. Throws on an unknown method,
  /// n_classes < 1, wrong sizes, negative or non-finite values, rows not
  /// summing to 1, window < 1 or floor outside [0, 1/C).
  OnlineSmoother(const std::string& method, int n_classes, std::vector<double> transition,
                 std::vector<double> initial, const SmoothOptions& options = {});

  void reset();
  /// The next frame: its C classifier scores (of score_kind) and raw label.
  SmoothStep step(const float* scores, std::int32_t raw_label, const std::string& score_kind);

  const std::string& method() const { return method_; }
  int classes() const { return n_; }
  /// score_kind of the smoothed scores for input scores of `input_kind`:
  /// "hmm_filtered", "window_votes" or input_kind itself ("none").
  std::string outputKind(const std::string& input_kind) const;

 private:
  std::string method_;
  int n_;
  std::vector<double> a_, pi_;
  SmoothOptions o_;
  bool started_ = false;
  std::vector<double> alpha_;         // hmm
  std::deque<std::int32_t> recent_;   // window: raw labels, oldest first
};

/// Runs one OnlineSmoother (constructed from method, p.scores.cols classes,
/// transition, initial, options) over the rows of p in `order` (a permutation
/// of 0..rows-1: the frame order); each result is written back at its row's
/// own index. reset_before (empty, or one flag per position of `order`)
/// restarts the filter before that position. The result's score_kind is
/// "hmm_filtered", "window_votes" or p.score_kind ("none"). Throws when order
/// is not a permutation of the rows, reset_before has another size, or p's
/// labels and scores disagree in size.
PredictionSet smoothSequence(const PredictionSet& p, const std::vector<std::size_t>& order,
                             const std::string& method, const std::vector<double>& transition,
                             const std::vector<double>& initial, const SmoothOptions& options = {},
                             const std::vector<bool>& reset_before = {});

/// Frame order from optional timestamps (seconds): when every frame has one, a
/// stable sort by timestamp (equal times keep their given order); when none
/// has, the identity (manifest order). Throws when only some frames have a
/// timestamp (naming the first frame index with and without) or one is not
/// finite.
std::vector<std::size_t> frameOrder(const std::vector<std::optional<double>>& timestamps);

/// One flag per position of `order`: true where the timestamp of frame
/// order[k] exceeds that of order[k-1] by more than `gap` seconds (never at
/// k = 0; none when gap <= 0 or a timestamp is missing). Use as reset_before.
std::vector<bool> resetsAtGaps(const std::vector<std::optional<double>>& timestamps,
                               const std::vector<std::size_t>& order, double gap);

}  // namespace semloc
