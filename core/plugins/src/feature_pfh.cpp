// Feature "pfh": Point Feature Histograms (pcl::PFHEstimation; PCL has no OMP
// version), 125 bins, at the keypoints over the frame's search surface. Its
// cost grows with the square of the neighbourhood: surface_voxel bounds it.
#include <pcl/features/pfh.h>

#include "semloc/feature_support.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace {

class PfhFeature final : public Feature {
 public:
  explicit PfhFeature(const Params& p)
      : radius_(checkedPositive(p, "radius", "feature pfh")),
        voxel_(p.num("surface_voxel")),
        min_nn_(p.integer("min_neighbours")) {}

  int dim() const override { return 125; }

  FeatureOutput compute(const FeatureInput& in) const override {
    pcl::PFHEstimation<PointT, pcl::Normal, pcl::PFHSignature125> est;
    return computeLocalFeature<decltype(est), pcl::PFHSignature125>(
        est, in, dim(), radius_, voxel_, min_nn_, [](const pcl::PFHSignature125& s) { return s.histogram; });
  }

 private:
  double radius_, voxel_;
  long long min_nn_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Feature, {"pfh",
                          "Point Feature Histogram (pcl::PFHEstimation), 125 bins",
                          {{"radius", 0.05, "support radius in metres"},
                           semloc::surfaceVoxelSpec(),
                           semloc::minNeighboursSpec()},
                          [](const semloc::Params& p) -> std::unique_ptr<semloc::Feature> {
                            return std::make_unique<semloc::PfhFeature>(p);
                          }})
