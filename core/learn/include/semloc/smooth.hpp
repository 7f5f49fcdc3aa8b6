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
#include "semloc/model.hpp"

namespace semloc {

/// Row-stochastic C x C matrix (row-major, row = from, column = to) of the
/// transitions of a labelled sequence, by transition model:
///  "directed"   cell (i, j) = count N_ij of consecutive pairs (labels[t-1],
///               labels[t]) = (i, j) plus `prior` (Dirichlet/Laplace
///               smoothing), each row divided by its sum. It assumes the
///               test walk goes through the rooms the way the training walk
///               did.
///  "symmetric"  the same with N_ij + N_ji: a room change counts both ways,
///               so a walk in the opposite direction is as likely.
///  "stay"       stay versus move: A_ii = 1 - m, A_ij = m / (C - 1), where m
///               = (moves + prior) / (pairs + 2 prior), the posterior mean of
///               the chance of leaving the room at a frame under a
///               Beta(prior, prior) prior (pairs = 0 and prior = 0: m = 1/2;
///               C = 1: A = [1]). Which rooms follow which is not assumed.
/// A row with no mass (directed/symmetric: a class never left while prior =
/// 0) is uniform. A label < 0 (unlabelled, or held out) breaks the chain: no
/// pair across it. Throws when n_classes < 1, prior < 0 or not finite, a
/// label >= n_classes, or the model is not one of transitionModels().
std::vector<double> transitionMatrix(const std::vector<std::int32_t>& labels, int n_classes, double prior,
                                     const std::string& model = "directed");

/// "stay", "symmetric", "directed".
const std::vector<std::string>& transitionModels();

/// The smoothing methods: "hmm", "window" (and "none", which is no method):
/// the one list smooth, localize, Makefile.pipeline and the grid take theirs from.
const std::vector<std::string>& smoothingMethods();
/// Throws unless `method` is "none" or one of smoothingMethods().
void checkSmoothingMethod(const std::string& method);

/// Class frequencies of the labels >= 0 plus `prior`, divided by their sum
/// (uniform when there is no mass). Same argument checks as transitionMatrix.
std::vector<double> initialDistribution(const std::vector<std::int32_t>& labels, int n_classes, double prior);

/// A classifier's C scores as a probability distribution: "calibrated",
/// "probability" and "neighbour_fraction" are taken as they are, "votes" are divided by their
/// sum (all zero: uniform); then every value becomes max(value, floor) and the
/// whole is renormalized, so no class is ever impossible (with floor = 0 an
/// all-zero distribution becomes uniform). Throws on an unknown score_kind, a
/// negative or non-finite score, C < 1 or a floor outside [0, 1).
std::vector<double> scoresToDistribution(const float* scores, int C, const std::string& score_kind, double floor);

struct SmoothOptions {
  double prior = 1.0;   // transitionMatrix / initialDistribution pseudo-count (recorded; the smoother gets them built)
  double floor = 0.01;  // emission floor of scoresToDistribution, in [0, 1/C)
  int window = 5;       // "window": frames in the majority vote (>= 1)
  std::string transition = "stay";  // transitionMatrix model (recorded; the smoother gets the matrix built)
  /// hmm: "posterior" (the emission is the calibrated class distribution
  /// itself) or "likelihood" (divided by the initial distribution, i.e. the
  /// training class frequencies, and renormalized: a scaled likelihood
  /// p(x|c)/p(x), as hybrid HMM/classifier systems use (Bourlard & Morgan
  /// 1994), so the prior is not counted twice and rare rooms are not drowned
  /// by the corridor)
  std::string emission = "posterior";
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

/// The values smoothing chooses among by block cross-validation on the
/// training walk (chooseSmoothing). A list of one value fixes it.
struct SmoothGrid {
  std::vector<std::string> emission{"posterior", "likelihood"};    // hmm
  std::vector<std::string> transition{"stay", "symmetric"};        // hmm
  std::vector<double> prior{0.01, 0.1, 1, 10, 100, 1000};         // hmm
  std::vector<double> floor{0.001, 0.003, 0.01, 0.03};            // hmm; those >= 1/C are left out
  std::vector<int> window{1, 3, 5, 7, 9, 13, 17};                  // window (1 = the raw labels)
};

/// A comma-separated list of values for one SmoothGrid entry ("1,10,100").
/// Throws naming `option` on an empty list, an empty item, or an item that
/// is not a plain number of the kind (transition: one of transitionModels();
/// prior: finite >= 0; floor: finite in [0, 1); window: decimal integer >= 1).
std::vector<std::string> parseTransitionList(const std::string& text, const std::string& option);
std::vector<std::string> parseEmissionList(const std::string& text, const std::string& option);
std::vector<double> parseNumberList(const std::string& text, const std::string& option, bool below_one);
std::vector<int> parseWindowList(const std::string& text, const std::string& option);

/// What smoothing runs with, and how it was chosen.
struct SmoothChoice {
  std::string method;               // hmm | window | none
  SmoothOptions options;            // the chosen transition, prior, floor, window
  std::vector<double> transition;   // C*C, from the whole training walk
  std::vector<double> initial;      // C
  bool tuned = false;               // chosen by CV among several candidates (else the grid had one)
  /// hmm, tuned: no candidate beat the raw labels out of fold (balanced
  /// accuracy, then accuracy), so the raw labels and scores pass through
  /// (OnlineSmoother "none"); `options` still name the best filter
  bool passthrough = false;
  /// What the OnlineSmoother runs: "none" when passthrough, else method.
  std::string filterMethod() const { return passthrough ? "none" : method; }
  /// {"folds", "metric": "balanced_accuracy", "frames", "raw": {accuracy,
  ///  balanced_accuracy} (the out-of-fold labels themselves), "chosen":
  ///  {emission, transition, prior, floor | window, accuracy,
  ///  balanced_accuracy} or, when passthrough, {raw: true, accuracy,
  ///  balanced_accuracy}, "best_filter" (the best candidate), "passthrough",
  ///  "grid": [{..., accuracy, balanced_accuracy}], "temperature"}; null when
  ///  the model has no out-of-fold predictions (then nothing was evaluated).
  Json cv;
};

/// Chooses the smoothing of `method` for a model: every candidate of the
/// grid (hmm: emission x transition x prior x floor, floors >= 1/C left out; window:
/// window; none: nothing) is run over the model's out-of-fold calibrated
/// scores (ModelInfo::calibration), block by block: for block f the filter
/// starts afresh at the block's first frame and its transitions and initial
/// distribution come from the training labels outside block f (the chain
/// broken there), so no candidate sees the labels it is scored on. The
/// candidate with the highest pooled balanced accuracy over all training
/// frames wins; ties: higher accuracy, then the earlier candidate in grid
/// order (emission, transition, prior, floor, as listed). For hmm the raw
/// labels compete too: when several candidates were scored and none beats the
/// out-of-fold raw labels (balanced accuracy, then accuracy), the choice is to
/// pass them through (passthrough). The transition and
/// initial distribution then come from the whole training walk. A grid of one
/// candidate per entry needs no out-of-fold predictions (it is still
/// evaluated when they exist). Throws when the model has fewer than 2
/// training frames (no transition to learn), several candidates need
/// choosing and the model has no out-of-fold predictions, or no floor is
/// below 1/C.
SmoothChoice chooseSmoothing(const std::string& method, const ModelInfo& model, const SmoothGrid& grid);

/// The OnlineSmoother a SmoothChoice describes (C classes).
OnlineSmoother makeSmoother(const SmoothChoice& c, int n_classes);

/// For log lines of smooth and localize: " (emission likelihood, transition
/// symmetric, prior 1, floor 0.001)" (hmm), " (window 3)" (window), "" (none);
/// with passthrough " (no filter beat the raw labels out of fold: passed
/// through; best filter emission ...)".
std::string describeOptions(const SmoothChoice& c);
/// "chosen by 5-block cross-validation on the 80 training frames: balanced
/// accuracy 0.3596 out of fold -> 0.3741 smoothed (96 candidates)" ("evaluated"
/// when not tuned); "" when nothing was evaluated (cv null).
std::string describeCv(const SmoothChoice& c);

}  // namespace semloc
