// Detector "us": Uniform Sampling (pcl::UniformSampling). One keypoint per
// voxel of edge `radius`: the real cloud point nearest the voxel centre.
#include <pcl/filters/uniform_sampling.h>

#include <algorithm>

#include "semloc/error.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace {

class UniformSamplingDetector final : public Detector {
 public:
  explicit UniformSamplingDetector(const Params& p) : radius_(checkedPositive(p, "radius", "detector us")) {}

  KeypointList detect(const FrameCloud& frame) const override {
    KeypointList out;
    const Cloud& c = *frame.cloud;
    if (countFinite(c) == 0) return out;
    pcl::UniformSampling<PointT> us(/*extract_removed_indices=*/true);
    us.setInputCloud(frame.cloud);
    us.setRadiusSearch(radius_);
    Cloud sampled;
    us.filter(sampled);
    // kept = every point minus the removed ones (NaN points and the points a
    // nearer one replaced in its voxel): the indices of the sampled points.
    std::vector<char> removed(c.size(), 0);
    for (auto i : *us.getRemovedIndices()) removed[static_cast<std::size_t>(i)] = 1;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (removed[i] || !pcl::isFinite(c[i])) continue;
      out.xyz.insert(out.xyz.end(), {c[i].x, c[i].y, c[i].z});
      out.index.push_back(static_cast<std::int64_t>(i));
      out.response.push_back(0.f);
    }
    if (out.size() != sampled.size())
      fail(frame.path, "uniform sampling: " + std::to_string(sampled.size()) + " points sampled but " +
                           std::to_string(out.size()) + " indices recovered");
    return out;
  }

 private:
  double radius_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Detector, {"us",
                           "Uniform Sampling (pcl::UniformSampling): the cloud point nearest the centre of "
                           "each occupied voxel",
                           {{"radius", 0.03, "voxel edge in metres"}},
                           [](const semloc::Params& p) -> std::unique_ptr<semloc::Detector> {
                             return std::make_unique<semloc::UniformSamplingDetector>(p);
                           }})
