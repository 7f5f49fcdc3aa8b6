// Feature "pfhrgb": PFH with colour ratios (pcl::PFHRGBEstimation; PCL has no
// OMP version), 250 bins: 125 geometric + 125 colour. PCL writes zeros for an
// empty neighbourhood; those keypoints are dropped (min_neighbours).
#include <pcl/features/pfhrgb.h>

#include "semloc/feature_support.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace {

class PfhRgbFeature final : public Feature {
 public:
  explicit PfhRgbFeature(const Params& p)
      : radius_(checkedPositive(p, "radius", "feature pfhrgb")),
        voxel_(p.num("surface_voxel")),
        min_nn_(p.integer("min_neighbours")) {}

  int dim() const override { return 250; }
  bool needsColor() const override { return true; }

  FeatureOutput compute(const FeatureInput& in) const override {
    pcl::PFHRGBEstimation<PointT, pcl::Normal, pcl::PFHRGBSignature250> est;
    return computeLocalFeature<decltype(est), pcl::PFHRGBSignature250>(
        est, in, dim(), radius_, voxel_, min_nn_, [](const pcl::PFHRGBSignature250& s) { return s.histogram; });
  }

 private:
  double radius_, voxel_;
  long long min_nn_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Feature, {"pfhrgb",
                          "PFH with RGB colour ratios (pcl::PFHRGBEstimation), 250 bins",
                          {{"radius", 0.05, "support radius in metres"},
                           semloc::surfaceVoxelSpec(),
                           semloc::minNeighboursSpec()},
                          [](const semloc::Params& p) -> std::unique_ptr<semloc::Feature> {
                            return std::make_unique<semloc::PfhRgbFeature>(p);
                          }})
