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
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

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
};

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

/// Fit on every frame of h (all must be labelled). prov is copied into the info.
Model trainModel(const HistogramSet& h, const std::string& histograms_path, const std::string& classifier,
                 const Params& params, const Provenance& prov);

/// Throws naming both files unless h (its header: dim, classes, encoding,
/// feature, detector) is what the model was trained on.
void checkHistogramsAgainstModel(const Model& m, const std::string& model_path, const HistogramSet& h,
                                 const std::string& histograms_path);

/// Predict every frame of h; checks dimension, class list and histogram kind
/// against the model, naming both files. Frames/classes copied from h.
PredictionArtifact classifyHistograms(const Model& m, const std::string& model_path, const HistogramSet& h,
                                      const std::string& histograms_path, const Provenance& prov);

}  // namespace semloc
