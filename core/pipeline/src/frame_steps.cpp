// The per-frame steps of detect, describe and encode, with their checks: the
// batch stages (pipeline.cpp) and localize (localize.cpp) call these, so a
// live frame goes through exactly the code and the checks a batch frame does.
#include "semloc/error.hpp"
#include "semloc/pipeline.hpp"

namespace semloc {

KeypointList detectFrame(const Detector& d, const FrameCloud& frame, const std::string& detector) {
  KeypointList k = d.detect(frame);
  if (k.xyz.size() != 3 * k.size() || k.response.size() != k.size())
    fail(frame.path, "detector " + detector + " returned inconsistent keypoint arrays");
  return k;
}

void describeFrame(const Feature& f, const std::string& feature, int dim, const FrameCloud& frame,
                   const KeypointList& k, const Params& normal_params, const std::string& keypoints_of,
                   FeatureOutput& out) {
  out = {};
  for (auto idx : k.index)
    if (idx >= static_cast<std::int64_t>(frame.cloud->size()))
      fail(frame.path, "keypoint index beyond the cloud: the keypoints of " + keypoints_of +
                           " do not belong to this cloud");
  if (k.size() == 0) return;  // empty, not missing
  auto normals = normalsFor(f, frame, normal_params);
  out = f.compute(FeatureInput{frame, *normals, k});
  checkFeatureOutput(out, dim, frame.path, feature, k.size());
}

void describeGlobalFrame(const Feature& f, const std::string& feature, int dim, const FrameCloud& frame,
                         const Params& normal_params, FeatureOutput& out) {
  out = {};
  auto normals = normalsFor(f, frame, normal_params);
  const KeypointList none;
  out = f.compute(FeatureInput{frame, *normals, none});
  checkFeatureOutput(out, dim, frame.path, feature, 0);
  if (out.keypoint.size() > 1) fail(frame.path, "global feature " + feature + " gave several descriptors");
}

void checkDictionaryFits(const std::string& feature, std::size_t dim, const Dictionary& dict, const std::string& path,
                         const std::string& dictionary_path) {
  if (dim != dict.dim || feature != dict.feature)
    fail(path, "holds " + feature + " descriptors of dimension " + std::to_string(dim) + " but the dictionary " +
                   (dictionary_path.empty() ? "" : dictionary_path + " ") + "is of " + dict.feature +
                   ", dimension " + std::to_string(dict.dim));
}

}  // namespace semloc
