// Feature "shot": Signature of Histograms of OrienTations
// (pcl::SHOTEstimationOMP, one thread), 352 bins. PCL leaves NaN where the
// local reference frame cannot be built: those descriptors are dropped.
#include <pcl/features/shot_omp.h>

#include "semloc/feature_support.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace {

class ShotFeature final : public Feature {
 public:
  explicit ShotFeature(const Params& p)
      : radius_(checkedPositive(p, "radius", "feature shot")),
        voxel_(p.num("surface_voxel")),
        min_nn_(p.integer("min_neighbours")) {}

  int dim() const override { return 352; }

  FeatureOutput compute(const FeatureInput& in) const override {
    pcl::SHOTEstimationOMP<PointT, pcl::Normal, pcl::SHOT352, pcl::ReferenceFrame> est(1);
    return computeLocalFeature<decltype(est), pcl::SHOT352>(
        est, in, dim(), radius_, voxel_, min_nn_, [](const pcl::SHOT352& s) { return s.descriptor; });
  }

 private:
  double radius_, voxel_;
  long long min_nn_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Feature, {"shot",
                          "SHOT (pcl::SHOTEstimationOMP, 1 thread), 352 bins; local reference frame of the same radius",
                          {{"radius", 0.08, "support radius in metres (also the local reference frame's)"},
                           semloc::surfaceVoxelSpec(),
                           semloc::minNeighboursSpec()},
                          [](const semloc::Params& p) -> std::unique_ptr<semloc::Feature> {
                            return std::make_unique<semloc::ShotFeature>(p);
                          }})
