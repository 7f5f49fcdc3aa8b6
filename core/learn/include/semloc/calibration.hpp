#pragma once
// Calibrated scores: a classifier's raw per-class scores turned into class
// probabilities that mean what they say, fitted on the training sequence
// without looking at any test frame.
//
//   outOfFold        every training frame predicted by a classifier fitted on
//                    the other contiguous blocks of the walk (blockFolds), with
//                    the hyper-parameters the full fit chose (tunedParams)
//   fitTemperature   temperature scaling (Guo et al., "On Calibration of
//                    Modern Neural Networks", ICML 2017): the one T > 0 that
//                    minimizes the negative log-likelihood of the out-of-fold
//                    truth under softmax(z / T)
//   calibrate        softmax(z / T) over the classes the classifier was
//                    trained on (the others get 0), z = logit(raw score)
//
// z per raw score kind: "probability" -> log(max(p, 1e-12)) (so softmax(z/T)
// is p^(1/T) renormalized); "decision", "votes", "neighbour_fraction" and any
// kind of a plug-in's own (higher = more likely) -> the score itself; the
// smoother's kinds ("hmm_filtered", "window_votes") and "" are refused. The calibrated score kind is "calibrated": C values >= 0
// summing to 1. Every function is deterministic (fixed-order double loops, a
// fixed search), so the same training data give the same T bit for bit.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "semloc/matrix.hpp"
#include "semloc/params.hpp"

namespace semloc {

inline constexpr const char* kCalibratedKind = "calibrated";

/// The out-of-fold predictions of a training walk.
struct OutOfFold {
  std::vector<int> fold;              // block of every training row (blockFolds)
  PredictionSet raw;                  // the fold classifiers' own labels and raw scores
  std::vector<std::uint8_t> present;  // rows x C: 1 where the class is in that row's fold training part
};

/// Predicts every row of x (labels y in [0, n_classes), rows in frame order)
/// with a fresh `classifier` made from `params` and fitted on the other
/// `folds` contiguous blocks. A fold whose training part holds one class
/// predicts that class (raw score 1 for it, 0 elsewhere, in the score kind of
/// the other folds). Throws when folds < 2 or folds > rows.
OutOfFold outOfFold(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes,
                    const std::string& classifier, const Params& params, int folds);

/// z of one raw score (see the header comment); throws on a smoother's kind.
double scoreLogit(float raw, const std::string& kind);

/// softmax(z / T) over the classes with present[c] != 0 (C values; null =
/// all present), 0 for the others; all absent: uniform. T must be > 0.
std::vector<float> calibrate(const float* raw, int C, const std::string& kind, double temperature,
                             const std::uint8_t* present);

struct TemperatureFit {
  double temperature = 1.0;
  bool fitted = false;           // false when no row's truth was among its present classes
  std::size_t rows = 0;          // rows the fit used
  double nll = 0.0, nll_at_1 = 0.0;  // mean negative log-likelihood at T and at T = 1
};

/// Minimizes the mean NLL over the rows whose truth is present (rows of raw
/// scores of `kind`, C per row; present: rows x C): a grid over log10 T in
/// [-3, 3] in steps of 1/16, then golden-section search between the best
/// grid point's neighbours (60 steps). Ties go to the smaller T.
TemperatureFit fitTemperature(const Matrix& raw, const std::string& kind, const std::vector<std::int32_t>& truth,
                              const std::vector<std::uint8_t>& present);

/// The calibration a model carries (model artifact group /calibration).
struct Calibration {
  std::string raw_kind;          // the classifier's own score kind
  TemperatureFit fit;            // fit.temperature: the T of the scores (1 when none was fitted)
  int folds = 0;                 // of the out-of-fold predictions below (0: none: too few frames)
  PredictionSet cv;              // out-of-fold: the fold classifiers' labels, calibrated scores (kind "calibrated")
  std::vector<std::int32_t> cv_fold;  // block of every training row
};

/// outOfFold + fitTemperature, and the out-of-fold scores calibrated with the
/// fitted T. folds is capped at the number of rows; fewer than 2 rows: no
/// out-of-fold predictions, T = 1 (folds = 0).
Calibration fitCalibration(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes,
                           const std::string& classifier, const Params& tuned_params, int folds);

/// A whole PredictionSet calibrated: labels kept, scores softmax(z / T) over
/// `present` (C values, classes of the training labels), kind "calibrated".
PredictionSet calibrateSet(const PredictionSet& raw, double temperature, const std::vector<std::uint8_t>& present);

}  // namespace semloc
