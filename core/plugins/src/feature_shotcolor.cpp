// Feature "shotcolor": Color-SHOT (pcl::SHOTColorEstimationOMP, one thread),
// 1344 bins: 352 shape + 992 CIELab colour. Dropped where the local reference
// frame fails (NaN), like shot.
#include <pcl/features/shot_omp.h>

#include "semloc/feature_support.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace {

class ShotColorFeature final : public Feature {
 public:
  explicit ShotColorFeature(const Params& p)
      : radius_(checkedPositive(p, "radius", "feature shotcolor")),
        voxel_(p.num("surface_voxel")),
        min_nn_(p.integer("min_neighbours")) {}

  int dim() const override { return 1344; }
  bool needsColor() const override { return true; }

  FeatureOutput compute(const FeatureInput& in) const override {
    pcl::SHOTColorEstimationOMP<PointT, pcl::Normal, pcl::SHOT1344, pcl::ReferenceFrame> est(
        /*describe_shape=*/true, /*describe_color=*/true, /*nr_threads=*/1);
    return computeLocalFeature<decltype(est), pcl::SHOT1344>(
        est, in, dim(), radius_, voxel_, min_nn_, [](const pcl::SHOT1344& s) { return s.descriptor; });
  }

 private:
  double radius_, voxel_;
  long long min_nn_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Feature, {"shotcolor",
                          "Color-SHOT (pcl::SHOTColorEstimationOMP, 1 thread), 1344 bins (shape + CIELab colour)",
                          {{"radius", 0.08, "support radius in metres (also the local reference frame's)"},
                           semloc::surfaceVoxelSpec(),
                           semloc::minNeighboursSpec()},
                          [](const semloc::Params& p) -> std::unique_ptr<semloc::Feature> {
                            return std::make_unique<semloc::ShotColorFeature>(p);
                          }})
