#pragma once
// The per-stage work behind the executables, callable from tests and from
// users' own programs. Frames are processed in parallel (TBB), each task with
// its own plug-in instance; results land in per-frame slots and are joined in
// sequence order, so outputs do not depend on the thread count.
#include <string>
#include <vector>

#include "semloc/kmeans.hpp"
#include "semloc/manifest.hpp"
#include "semloc/schema.hpp"

namespace semloc {

/// detect: keypoints for every frame of `sequence`.
KeypointSet detectSequence(const Manifest& m, const std::string& sequence, const std::string& detector,
                           const Params& params, Provenance prov);

/// describe: local descriptors at the keypoints (normals computed once per frame).
/// `normal_params` resolved against normalParamSpecs() (semloc/normals.hpp).
DescriptorSet describeKeypoints(const KeypointSet& kp, const Camera& camera, const std::string& feature,
                                const Params& params, const Params& normal_params, Provenance prov);

/// describe with a global feature (ESF): one descriptor per frame, written
/// with the histogram schema (encoding "global") so train reads it directly.
HistogramSet describeGlobal(const Manifest& m, const std::string& sequence, const std::string& feature,
                            const Params& params, const Params& normal_params, Provenance prov);

/// cluster: dictionary from all descriptors of one (training) artifact.
Dictionary buildDictionary(const DescriptorSet& d, const KMeansOptions& o, Provenance prov);

/// encode: one L1-normalized BoW histogram per frame (zero row for a frame without descriptors).
HistogramSet encodeHistograms(const DescriptorSet& d, const Dictionary& dict, Provenance prov);

}  // namespace semloc
