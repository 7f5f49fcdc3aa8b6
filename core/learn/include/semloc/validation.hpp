#pragma once
// k-fold cross-validation within one sequence (the paper's "validate"), and
// the deterministic fold assignments the svm's grid search uses too.
//
// The frames of a sequence are consecutive frames of one walk, so neighbouring
// frames are near duplicates. Random folds put such twins on both sides of
// every split and the held-out accuracy then measures recall of the training
// frames, not generalisation (close to 1.0 where a held-out sequence gives
// 0.5-0.7). Hence two splits:
//   "blocks" (the default everywhere): `folds` contiguous blocks of the samples
//            in their given order (frame order), blockFolds(); only the frames
//            at the block borders have twins across the split.
//   "random": stratified, seeded folds, stratifiedFolds().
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

/// Fold index in [0, folds) of every one of n samples in sequence order:
/// fold of sample i = floor(i * folds / n), i.e. `folds` contiguous blocks,
/// fold 0 first, sizes differing by at most one. No randomness, no look at
/// the labels: a block may hold few classes, so a fold's training part may
/// lack whole classes and its test part may hold classes the training part
/// never saw. Throws if folds < 2 or folds > n.
std::vector<int> blockFolds(std::size_t n, int folds);

/// Throws semloc::Error "<what> '<split>' is not one of blocks, random" unless
/// split is "blocks" or "random".
void checkFoldSplit(const std::string& split, const std::string& what);

/// split "blocks": blockFolds(y.size(), folds) (seed unused); split "random":
/// stratifiedFolds(y, n_classes, folds, seed). Either way throws if folds < 2,
/// folds > y.size(), a label is outside [0, n_classes) or split is another
/// string (the message names the accepted values).
std::vector<int> makeFolds(const std::vector<std::int32_t>& y, int n_classes, int folds, const std::string& split,
                           std::uint64_t seed);

/// A grid search's values: comma-separated positive finite numbers (svm's and
/// linear's c_grid). Empty, or an item that is not one, throws semloc::Error
/// "<owner>: <name>: '<item>' is not a positive number (<name>=<text>)".
std::vector<double> parseGrid(const std::string& text, const std::string& owner, const std::string& name);

/// Balanced class weights (scikit-learn's class_weight="balanced": n / (classes
/// present * count of the class)) for libsvm's and liblinear's weight_label /
/// weight arrays: count[c] is how many of the n training rows have class c;
/// classes with no row get no weight. Appends to label and weight.
void balancedClassWeights(const std::vector<int>& count, std::size_t n, std::vector<int>& label,
                          std::vector<double>& weight);

/// The rows `rows` of x, in that order.
Matrix selectRows(const Matrix& x, const std::vector<std::size_t>& rows);

/// The rows of fold f (test) and of every other fold (train), ascending.
struct FoldRows {
  std::vector<std::size_t> train, test;
};
FoldRows foldRows(const std::vector<int>& fold, int f);

/// Fits c on rows `rows` of (x, y) with all n_classes (also when those rows
/// lack some). Throws what the fit throws.
void fitOnRows(Classifier& c, const Matrix& x, const std::vector<std::int32_t>& y, int n_classes,
               const std::vector<std::size_t>& rows);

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
  std::string split;       // "blocks" | "random" (see makeFolds)
  std::uint64_t seed = 0;  // the folds' seed (used by "random" only)
  std::vector<FoldResult> fold;
  double mean_accuracy = 0.0, std_accuracy = 0.0;  // std: sample standard deviation over folds (0 for 1 fold)
  double mean_balanced_accuracy = 0.0;
  Metrics pooled;                                   // all held-out predictions together
  /// {"classifier", "params", "folds", "split", "seed", "n_frames", "classes",
  ///  "per_fold": [{"fold","train","test","accuracy","balanced_accuracy","fit_info"}],
  ///  "mean_accuracy", "std_accuracy", "mean_balanced_accuracy",
  ///  "pooled": {"accuracy","balanced_accuracy","confusion" (rows = truth)}}
  Json toJson(const ClassList& classes) const;
};

/// Every sample is predicted exactly once, by a classifier fitted on the other
/// folds (a fresh plug-in object per fold, made from `params`). Folds from
/// makeFolds(y, n_classes, folds, split, seed); the rows of x must be in frame
/// order for "blocks" to mean anything. Every fold's classifier is fitted with
/// the full n_classes, also when its training part lacks some classes (it then
/// never predicts them; the test part may hold them, they count as errors).
/// Per fold: accuracy, and balanced accuracy = mean recall over the classes
/// present in the fold's test part. Labels must all be in [0, n_classes). A
/// fold the classifier cannot fit (e.g. svm on a training part of a single
/// class) throws semloc::Error "fold f (split, training part holds k of n
/// classes): <cause>".
ValidationResult crossValidate(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes,
                               const std::string& classifier, const Params& params, int folds,
                               const std::string& split, std::uint64_t seed);

}  // namespace semloc
