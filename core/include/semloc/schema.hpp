#pragma once
// THE artifact schema. Every HDF5 file a semloc stage writes is defined here:
// its kind, dataset names, element types and attributes. docs/artifacts.md
// explains the same for someone holding only h5py or h5dump; keep them in step.
//
// Common to every artifact (root group attributes):
//   semloc_artifact  string  kind: keypoints | descriptors | dictionary | histograms | model | predictions
//   semloc_stage     string  executable that wrote it (detect, describe, ...)
//   semloc_version   string  project version
//   semloc_params    string  JSON object: the stage's resolved options (no thread count: it never changes output)
//   semloc_inputs    string  JSON array of {"path", "xxh3_64"} for the files read
//   semloc_schema    int     schema version (kSchemaVersion)
//
// Per-frame artifacts (keypoints, descriptors, histograms, predictions) also hold
//   /classes/code   string[C]   class codes in index order ("CR", ...)
//   /classes/name   string[C]   class names ("Corridor", ...)
//   /frames/id      string[N]   frame ids in sequence order
//   /frames/cloud   string[N]   cloud path as resolved from the manifest
//   /frames/label   int32[N]    index into /classes, -1 when unlabeled
//   root attribute  semloc_sequence  string  sequence name
// Ragged per-frame data are CSR: a values dataset plus
//   offsets uint64[N+1], rows of frame i are [offsets[i], offsets[i+1]).
#include <cstdint>
#include <string>
#include <vector>

#include "semloc/params.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace schema {

inline constexpr std::int64_t kSchemaVersion = 1;

// root attributes
inline constexpr const char* kArtifact = "semloc_artifact";
inline constexpr const char* kStage = "semloc_stage";
inline constexpr const char* kVersion = "semloc_version";
inline constexpr const char* kParams = "semloc_params";
inline constexpr const char* kInputs = "semloc_inputs";
inline constexpr const char* kSchema = "semloc_schema";
inline constexpr const char* kSequence = "semloc_sequence";

// artifact kinds
inline constexpr const char* kKeypoints = "keypoints";
inline constexpr const char* kDescriptors = "descriptors";
inline constexpr const char* kDictionary = "dictionary";
inline constexpr const char* kHistograms = "histograms";
inline constexpr const char* kModel = "model";
inline constexpr const char* kPredictions = "predictions";

// shared groups
inline constexpr const char* kClasses = "classes";   // code, name
inline constexpr const char* kFrames = "frames";     // id, cloud, label (+ per-frame counts)

// keypoints: /keypoints/{offsets uint64[N+1], xyz float32[M,3], index int64[M], response float32[M]}
//            /frames/count uint64[N]; attribute detector (string)
// descriptors: /descriptors/{offsets uint64[N+1], values float32[M,D], keypoint int64[M]}
//            /frames/keypoints uint64[N], /frames/dropped uint32[N]; attributes detector, feature, dim
// dictionary: /centroids float32[K,D], /cluster_size uint64[K]; attributes feature, detector, k, dim,
//            seed, iterations, inertia, samples
// histograms: /histograms float32[N,D] (L1-normalized BoW, or a global descriptor),
//            /frames/descriptors uint64[N] (local descriptors that voted; global: 1, or 0 when the frame gave none); attributes encoding ("bow" | "global"), feature, detector, dim
// model:     /classes/{code,name}, /train/{labels int32[N], ids string[N]} (attribute sequence),
//            /model group (classifier-specific, below); attributes classifier, classifier_params (JSON),
//            fit_info (JSON), dim, encoding, feature, detector (of the training histograms).
//            Read and written by semloc/model.hpp.
//   svm /model: libsvm_model (string: libsvm's own model text, support vectors numbered 1..n_sv),
//            support_vectors float32[n_sv,D], sv_train_index int64[n_sv], class_index int32[n_labels] (libsvm label order);
//            attributes gamma, gamma_scale, C, mean_chi2, dim, n_classes, probability
//   knn /model: train float32[N,D], labels int32[N]; attributes k, distance, dim, n_classes
// predictions: /predicted int32[N], /scores float32[N,C]; attributes classifier, score_kind
}  // namespace schema

struct ClassList {
  std::vector<std::string> code, name;
  std::size_t size() const { return code.size(); }
  int index(const std::string& code) const;  // -1 if absent
};

struct FrameTable {
  std::vector<std::string> id, cloud;
  std::vector<std::int32_t> label;
  std::size_t size() const { return id.size(); }
};

/// Which stage wrote an artifact and from what.
struct Provenance {
  std::string stage;
  Json params = Json::object();
  Json inputs = Json::array();  // [{"path":..., "xxh3_64":...}]
  std::string version;          // filled on write
};

/// Fields shared by all per-frame artifacts.
struct SequenceHeader {
  Provenance prov;
  std::string sequence;
  ClassList classes;
  FrameTable frames;
};

struct KeypointSet : SequenceHeader {
  std::string detector;
  std::vector<std::uint64_t> offsets;   // N+1
  std::vector<float> xyz;               // M*3
  std::vector<std::int64_t> index;      // M
  std::vector<float> response;          // M
};

struct DescriptorSet : SequenceHeader {
  std::string detector, feature;
  std::uint32_t dim = 0;
  std::vector<std::uint64_t> offsets;   // N+1
  std::vector<float> values;            // M*dim
  std::vector<std::int64_t> keypoint;   // M
  std::vector<std::uint64_t> keypoints; // N: keypoints the frame had
  std::vector<std::uint32_t> dropped;   // N: descriptors not written
  std::size_t count() const { return keypoint.size(); }
};

struct Dictionary {
  Provenance prov;
  std::string detector, feature;
  std::uint32_t dim = 0, k = 0;
  std::vector<float> centroids;         // k*dim
  std::vector<std::uint64_t> cluster_size;
  std::uint64_t seed = 0, iterations = 0, samples = 0;
  double inertia = 0.0;
};

struct HistogramSet : SequenceHeader {
  std::string encoding;                 // "bow" or "global"
  std::string detector, feature;
  Matrix histograms;                    // N x dim
  std::vector<std::uint64_t> descriptors; // N: local descriptors that voted (1 for global)
};

struct PredictionArtifact : SequenceHeader {
  std::string classifier;
  PredictionSet predictions;            // label N, scores N x C
};

// ------------------------------------------------------------ read / write
// Writers are atomic (see H5Writer). Readers check the artifact kind, the
// schema version and every size relation, and throw semloc::Error naming the
// file and what is wrong.
void writeKeypoints(const std::string& path, const KeypointSet& k);
KeypointSet readKeypoints(const std::string& path);
void writeDescriptors(const std::string& path, const DescriptorSet& d);
DescriptorSet readDescriptors(const std::string& path);
void writeDictionary(const std::string& path, const Dictionary& d);
Dictionary readDictionary(const std::string& path);
void writeHistograms(const std::string& path, const HistogramSet& h);
HistogramSet readHistograms(const std::string& path);
void writePredictions(const std::string& path, const PredictionArtifact& p);
PredictionArtifact readPredictions(const std::string& path);

/// Kind of an existing artifact (value of semloc_artifact), error if not one.
std::string artifactKind(const std::string& path);

// low-level pieces used by the model writer/reader and tests
class H5Group;
void writeProvenance(H5Group& root, const char* kind, const Provenance& p);
Provenance readProvenance(const H5Group& root, const char* expected_kind);
void writeHeader(H5Group& root, const SequenceHeader& h);
void readHeader(const H5Group& root, SequenceHeader& h);

}  // namespace semloc
