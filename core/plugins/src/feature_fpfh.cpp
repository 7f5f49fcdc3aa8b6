// Feature "fpfh": Fast Point Feature Histograms (pcl::FPFHEstimationOMP, one
// thread), 33 bins, at the keypoints over the frame's search surface.
#include <pcl/features/fpfh_omp.h>

#include "semloc/feature_support.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace {

class FpfhFeature final : public Feature {
 public:
  explicit FpfhFeature(const Params& p)
      : radius_(checkedPositive(p, "radius", "feature fpfh")),
        voxel_(p.num("surface_voxel")),
        min_nn_(p.integer("min_neighbours")) {}

  int dim() const override { return 33; }

  FeatureOutput compute(const FeatureInput& in) const override {
    pcl::FPFHEstimationOMP<PointT, pcl::Normal, pcl::FPFHSignature33> est(1);
    return computeLocalFeature<decltype(est), pcl::FPFHSignature33>(
        est, in, dim(), radius_, voxel_, min_nn_, [](const pcl::FPFHSignature33& s) { return s.histogram; });
  }

 private:
  double radius_, voxel_;
  long long min_nn_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Feature, {"fpfh",
                          "Fast Point Feature Histogram (pcl::FPFHEstimationOMP, 1 thread), 33 bins",
                          {{"radius", 0.05, "support radius in metres"},
                           semloc::surfaceVoxelSpec(),
                           semloc::minNeighboursSpec()},
                          [](const semloc::Params& p) -> std::unique_ptr<semloc::Feature> {
                            return std::make_unique<semloc::FpfhFeature>(p);
                          }})
