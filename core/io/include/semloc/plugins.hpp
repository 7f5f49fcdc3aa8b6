#pragma once
// The four plug-in kinds (detectors, features, encoders, classifiers). Each plug-in object is created per TBB task from
// its resolved parameters (PCL estimators keep working state in members, so
// nothing is shared between tasks), and must be deterministic.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "semloc/cloud.hpp"
#include "semloc/matrix.hpp"
#include "semloc/registry.hpp"

namespace semloc {

// ---------------------------------------------------------------- detectors
struct KeypointList {
  std::vector<float> xyz;          // 3 per keypoint
  std::vector<std::int64_t> index; // index of the point in the organized cloud, -1 if not a cloud point
  std::vector<float> response;     // detector score per keypoint (0 when the detector has none)
  std::size_t size() const { return index.size(); }
};

class Detector {
 public:
  static constexpr const char* kKind = "detector";
  virtual ~Detector() = default;
  /// Called once, single-threaded, before any parallel region (e.g. to build
  /// pcl::RangeImage's lazy lookup tables).
  virtual void prepare() {}
  virtual KeypointList detect(const FrameCloud& frame) const = 0;
};

// ---------------------------------------------------------------- features
/// What describe hands a feature for one frame.
struct FeatureInput {
  const FrameCloud& frame;
  const Normals& normals;          // one per cloud point (organized like the cloud), NaN where undefined;
                                   // empty when the feature's needsNormals() is false
  const KeypointList& keypoints;
};

struct FeatureOutput {
  std::vector<float> values;            // dim() per descriptor, all finite
  std::vector<std::int64_t> keypoint;   // for each descriptor: index into the frame's keypoints, -1 for global
  std::uint32_t dropped = 0;            // descriptors not written (NaN / empty neighbourhood)
};

class Feature {
 public:
  static constexpr const char* kKind = "feature";
  virtual ~Feature() = default;
  virtual void prepare() {}
  virtual int dim() const = 0;
  /// Needs the rgb of the cloud: describe refuses clouds without colour.
  virtual bool needsColor() const { return false; }
  /// Reads FeatureInput::normals: describe computes them only for features
  /// that do (the others get an empty cloud).
  virtual bool needsNormals() const { return true; }
  /// Global (one descriptor per frame, no keypoints): ESF. Its output goes
  /// straight to train/classify with the histogram schema.
  virtual bool isGlobal() const { return false; }
  virtual FeatureOutput compute(const FeatureInput& in) const = 0;
};

// ---------------------------------------------------------------- encoders
struct Dictionary;  // semloc/schema.hpp

/// Turns one set of local descriptors (a frame, or one cell of a spatial
/// pyramid) into a fixed-length vector against a dictionary. Made per TBB task
/// from its resolved parameters, then bound once to the dictionary; encode()
/// is const and deterministic (the same descriptors give the same bytes
/// whatever the thread count).
class Encoder {
 public:
  static constexpr const char* kKind = "encoder";
  virtual ~Encoder() = default;
  /// Binds the encoder to the dictionary it encodes against (called once,
  /// before encode). Throws semloc::Error saying what is missing when the
  /// dictionary cannot serve it (fisher: a dictionary without a GMM).
  virtual void prepare(const Dictionary& dict) = 0;
  /// Length of one encoding (after prepare): bow/soft K, vlad K*D, fisher 2*K*D.
  virtual std::size_t dim() const = 0;
  /// Encodes `rows` descriptors (row-major, the dictionary's dim floats each)
  /// into out[0, dim()), normalized as the encoder defines; rows == 0 gives
  /// all zeros.
  virtual void encode(const float* x, std::size_t rows, float* out) const = 0;
  /// True when every encoding is >= 0 (histograms: the chi-square and
  /// intersection kernels apply); false for signed encodings (vlad, fisher),
  /// which suit a linear classifier.
  virtual bool nonNegative() const { return true; }
  /// True when the encoder needs the dictionary's GMM (fisher): the pipeline
  /// then has `cluster --gmm` fit one.
  virtual bool needsGmm() const { return false; }
};

// ---------------------------------------------------------------- classifiers
class H5Group;  // semloc/h5io.hpp

class Classifier {
 public:
  static constexpr const char* kKind = "classifier";
  virtual ~Classifier() = default;
  /// y holds class indices in [0, n_classes).
  virtual void fit(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes) = 0;
  virtual PredictionSet predict(const Matrix& x) const = 0;
  /// Everything needed to predict later, inside the model file's /model group.
  virtual void save(H5Group& group) const = 0;
  virtual void load(const H5Group& group) = 0;
  /// Facts worth recording about the fit (chosen C, gamma, CV accuracy...).
  virtual Json fitInfo() const { return Json::object(); }
  /// The parameter values the fit chose itself (svm: C and gamma_scale of its
  /// grid search, and cv_folds 0), merged over the resolved parameters to fit
  /// the same model on part of the data without searching again (the
  /// out-of-fold predictions of calibration.hpp). Empty: nothing chosen.
  virtual Json tunedParams() const { return Json::object(); }
};

using DetectorRegistry = Registry<Detector>;
using FeatureRegistry = Registry<Feature>;
using EncoderRegistry = Registry<Encoder>;
using ClassifierRegistry = Registry<Classifier>;

}  // namespace semloc
