// Detector "harris3d": pcl::HarrisKeypoint3D (Harris response of the normals'
// covariance in a sphere) on the frame's normals, non-maximum suppression on,
// no refinement, so every keypoint is a real cloud point. The response is
// evaluated on the frame thinned to one real point per surface_voxel.
#include <pcl/keypoints/harris_3d.h>
#include <pcl/search/kdtree.h>

#include <algorithm>

#include "semloc/error.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/normals.hpp"
#include "semloc/parallel.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace {

class Harris3dDetector final : public Detector {
 public:
  explicit Harris3dDetector(const Params& p)
      : params_(p),
        radius_(checkedPositive(p, "radius", "detector harris3d")),
        voxel_(p.num("surface_voxel")),
        threshold_(p.num("threshold")),
        nonmax_(p.flag("non_max_suppression")) {}

  KeypointList detect(const FrameCloud& frame) const override {
    KeypointList out;
    const Cloud& c = *frame.cloud;
    if (countFinite(c) == 0) return out;
    const auto normals = computeNormals(frame, params_);
    // the response is computed at every point of the (thinned) surface: real
    // cloud points with a finite normal, one per voxel
    const Surface s = makeSurface(frame, *normals, voxel_);
    if (s.empty()) return out;
    using Harris = pcl::HarrisKeypoint3D<PointT, pcl::PointXYZI, pcl::Normal>;
    Harris h(Harris::HARRIS, static_cast<float>(radius_), static_cast<float>(threshold_));
    // PCL's OpenMP threads: 1 inside a batch stage's frame tasks, every core
    // for a frame on its own (localize); the order is fixed below
    h.setNumberOfThreads(static_cast<unsigned int>(libraryThreads()));
    h.setInputCloud(s.cloud);
    h.setNormals(s.normals);
    h.setNonMaxSupression(nonmax_);
    h.setRefine(false);
    h.setRadius(static_cast<float>(radius_));
    h.setThreshold(static_cast<float>(threshold_));
    h.setSearchMethod(s.tree);
    pcl::PointCloud<pcl::PointXYZI> kps;
    h.compute(kps);
    const auto kidx = h.getKeypointsIndices();
    if (kidx->indices.size() != kps.size())
      fail(frame.path, "harris3d: keypoint indices do not match the keypoints");
    // with several threads PCL appends the maxima in any order: ascending
    // surface index, the order of one thread
    std::vector<std::size_t> order(kps.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return kidx->indices[a] < kidx->indices[b]; });
    for (const std::size_t k : order) {
      const auto i = static_cast<std::size_t>(s.index[static_cast<std::size_t>(kidx->indices[k])]);
      if (!pcl::isFinite(c[i]) || !std::isfinite(kps[k].intensity)) continue;
      // without non-maximum suppression PCL returns every point; keep the ones over threshold
      if (!nonmax_ && kps[k].intensity < threshold_) continue;
      out.xyz.insert(out.xyz.end(), {c[i].x, c[i].y, c[i].z});
      out.index.push_back(static_cast<std::int64_t>(i));
      out.response.push_back(kps[k].intensity);
    }
    return out;
  }

 private:
  Params params_;
  double radius_, voxel_, threshold_;
  bool nonmax_;
};

ParamSpecs harrisSpecs() {
  return concatSpecs(
      {{"radius", 0.03,
        "radius in metres of the sphere whose normals enter the covariance, and of the non-maximum "
        "suppression (0.03: about 1000-1500 keypoints on 640x480 Kinect room views 2-5 m away, a few "
        "dozen on close-range table-top views)"},
       {"threshold", 0.01, "minimum Harris response of a keypoint"},
       {"surface_voxel", 0.01,
        "the response is computed at one real cloud point per voxel of this edge in metres (bounds the cost on "
        "close-range frames); 0 = at every valid point"},
       {"non_max_suppression", true, "keep only local maxima of the response within radius"}},
      normalParamSpecs());
}

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Detector, {"harris3d",
                           "Harris 3D (pcl::HarrisKeypoint3D, HARRIS response) on the frame's normals, "
                           "non-maximum suppression, keypoints are cloud points",
                           semloc::harrisSpecs(),
                           [](const semloc::Params& p) -> std::unique_ptr<semloc::Detector> {
                             return std::make_unique<semloc::Harris3dDetector>(p);
                           }})
