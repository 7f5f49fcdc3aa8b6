#pragma once
// The model artifact (kind "model", written by train, read by classify):
//   root attributes  (common provenance, see schema.hpp) and
//     classifier         string  plug-in name ("svm", "knn")
//     classifier_params  string  JSON object: the plug-in's resolved parameters
//     fit_info           string  JSON object: Classifier::fitInfo() (chosen C, gamma, CV grid...)
//     dim                int     histogram dimension
//     encoding, feature, detector  string  of the training histograms ("bow"/"global", ...)
//     codebook, recipe   string  of the training histograms (their dictionary; how a frame is described)
//   /classes/{code, name}  string[C]  class list (index order) the labels refer to
//   /train/labels          int32[N]   training labels (indices into /classes)
//   /train/ids             string[N]  training frame ids; attribute sequence (string)
//   /model                 group      classifier-specific (Classifier::save; see the plug-in's file)
//   /calibration           group      (calibration.hpp) attributes raw_kind (string: the classifier's
//                                     own score kind), temperature, fitted (0/1), fit_rows, nll, nll_at_1,
//                                     folds (int: contiguous blocks of the out-of-fold predictions, 0 = none);
//                                     with folds > 0: cv_labels int32[N] (the fold classifiers' labels),
//                                     cv_scores float32[N, C] (their calibrated scores), cv_fold int32[N]
//                                     (block of each training frame). Absent in models of older semlocs:
//                                     their scores are then the classifier's own.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "semloc/calibration.hpp"
#include "semloc/params.hpp"
#include "semloc/plugins.hpp"
#include "semloc/schema.hpp"

namespace semloc {

struct ModelInfo {
  Provenance prov;
  std::string classifier;
  Json classifier_params = Json::object();
  Json fit_info = Json::object();
  std::uint32_t dim = 0;
  std::string encoding, feature, detector;  // of the training histograms
  std::string codebook;                     // their dictionary's identity (HistogramSet::codebook)
  std::string recipe;                       // how their frames were described (HistogramSet::recipe)
  std::string sequence;                     // training sequence
  ClassList classes;
  std::vector<std::int32_t> train_labels;
  std::vector<std::string> train_ids;
  /// temperature scaling of the scores, with the out-of-fold predictions of
  /// the training walk it was fitted on (smoothing tunes itself on them)
  std::optional<Calibration> calibration;
};

/// 1 for each of the C classes that occurs in the training labels.
std::vector<std::uint8_t> trainedClasses(const ModelInfo& info);

struct Model {
  ModelInfo info;
  std::unique_ptr<Classifier> classifier;  // fitted (or loaded)
};

void writeModel(const std::string& path, const ModelInfo& info, const Classifier& c);
/// Checks kind, schema, sizes; makes the plug-in from classifier_params and
/// loads /model. Errors name the file.
Model readModel(const std::string& path);

/// Resolve --param overrides for a classifier. When `seed` is given and the
/// plug-in declares an integer "seed" parameter, it is set to *seed (an
/// explicit seed=... override as well as --seed is an error).
Params resolveClassifierParams(const std::string& classifier, const std::vector<std::string>& overrides,
                               std::optional<std::uint64_t> seed);

/// Throws naming `path` if a frame is unlabeled.
void requireLabels(const HistogramSet& h, const std::string& path);

/// Fit on every frame of h (all must be labelled). prov is copied into the
/// info. Then, with calibration_folds >= 2, the calibration: out-of-fold
/// predictions over that many contiguous blocks of the frames (capped at the
/// frame count) with the parameters the fit chose (Classifier::tunedParams),
/// and the temperature fitted on them (calibration.hpp).
Model trainModel(const HistogramSet& h, const std::string& histograms_path, const std::string& classifier,
                 const Params& params, const Provenance& prov, int calibration_folds = 5);

/// The classifier's predictions, its scores calibrated with the model's
/// temperature (kind "calibrated") when the model has a calibration, else
/// its own. Labels are the classifier's.
PredictionSet predictCalibrated(const Model& m, const Matrix& x);

/// Throws naming both files unless h (its header: dim, classes, encoding,
/// feature, detector) is what the model was trained on.
void checkHistogramsAgainstModel(const Model& m, const std::string& model_path, const HistogramSet& h,
                                 const std::string& histograms_path);

}  // namespace semloc
