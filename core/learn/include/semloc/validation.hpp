#pragma once
// k-fold cross-validation within one sequence (the paper's "validate"), and
// the deterministic stratified fold assignment the svm's grid search uses too.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "semloc/metrics.hpp"
#include "semloc/params.hpp"
#include "semloc/plugins.hpp"
#include "semloc/schema.hpp"

namespace semloc {

/// Fold index in [0, folds) of every sample. Stratified and seeded: class by
/// class (class index order), the sample indices of the class (ascending) are
/// shuffled by Fisher-Yates driven by std::mt19937_64(seed) (j = rng() % (i+1),
/// fully specified by the standard, so identical on every platform), then dealt
/// to folds round-robin; the round-robin position carries over from one class
/// to the next, so fold sizes differ by at most one and each class is spread
/// as evenly as possible. Throws if folds < 2, folds > y.size() or a label is
/// outside [0, n_classes).
std::vector<int> stratifiedFolds(const std::vector<std::int32_t>& y, int n_classes, int folds,
                                 std::uint64_t seed);

/// The rows `rows` of x, in that order.
Matrix selectRows(const Matrix& x, const std::vector<std::size_t>& rows);

struct FoldResult {
  std::size_t train = 0, test = 0;
  double accuracy = 0.0;
  double balanced_accuracy = 0.0;  // mean recall over classes present in the fold's test part
  Json fit_info = Json::object();
};

struct ValidationResult {
  std::string classifier;
  Json params = Json::object();  // resolved classifier parameters
  int folds = 0;
  std::uint64_t seed = 0;
  std::vector<FoldResult> fold;
  double mean_accuracy = 0.0, std_accuracy = 0.0;  // std: sample standard deviation over folds (0 for 1 fold)
  double mean_balanced_accuracy = 0.0;
  Metrics pooled;                                   // all held-out predictions together
  /// {"classifier", "params", "folds", "seed", "n_frames", "classes",
  ///  "per_fold": [{"fold","train","test","accuracy","balanced_accuracy","fit_info"}],
  ///  "mean_accuracy", "std_accuracy", "mean_balanced_accuracy",
  ///  "pooled": {"accuracy","balanced_accuracy","confusion" (rows = truth)}}
  Json toJson(const ClassList& classes) const;
};

/// Every sample is predicted exactly once, by a classifier fitted on the other
/// folds (a fresh plug-in object per fold, made from `params`). Folds from
/// stratifiedFolds(y, n_classes, folds, seed). Labels must all be in [0, n_classes).
ValidationResult crossValidate(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes,
                               const std::string& classifier, const Params& params, int folds,
                               std::uint64_t seed);

}  // namespace semloc
