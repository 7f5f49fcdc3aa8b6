// Detector "narf": pcl::NarfKeypoint on a planar range image made from the
// organized cloud and the camera intrinsics (pixel-aligned with the cloud, so
// every keypoint is the cloud point of its pixel).
#include <pcl/features/range_image_border_extractor.h>
#include <pcl/keypoints/narf_keypoint.h>

#include "semloc/error.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace {

class NarfDetector final : public Detector {
 public:
  explicit NarfDetector(const Params& p)
      : support_(checkedPositive(p, "support_size", "detector narf")),
        min_interest_(p.num("min_interest_value")) {}

  void prepare() override { prepareRangeImageTables(); }

  KeypointList detect(const FrameCloud& frame) const override {
    KeypointList out;
    const Cloud& c = *frame.cloud;
    if (c.height < 2) fail(frame.path, "detector narf needs an organized cloud");
    if (countFinite(c) == 0) return out;
    auto ri = makeRangeImage(frame);
    pcl::RangeImageBorderExtractor border;
    border.getParameters().max_no_of_threads = 1;
    pcl::NarfKeypoint narf(&border);
    narf.getParameters().support_size = static_cast<float>(support_);
    narf.getParameters().min_interest_value = static_cast<float>(min_interest_);
    narf.getParameters().max_no_of_threads = 1;
    narf.setRangeImage(ri.get());
    pcl::PointCloud<int> kidx;
    narf.compute(kidx);
    const float* interest = narf.getInterestImage();
    for (int pix : kidx) {
      if (pix < 0 || static_cast<std::size_t>(pix) >= c.size())
        fail(frame.path, "narf: keypoint pixel outside the image");
      const auto i = static_cast<std::size_t>(pix);
      if (!pcl::isFinite(c[i])) continue;
      out.xyz.insert(out.xyz.end(), {c[i].x, c[i].y, c[i].z});
      out.index.push_back(static_cast<std::int64_t>(i));
      out.response.push_back(interest ? interest[i] : 0.f);
    }
    return out;
  }

 private:
  double support_, min_interest_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Detector, {"narf",
                           "NARF keypoints (pcl::NarfKeypoint) on the frame's planar range image",
                           {{"support_size", 0.20, "diameter in metres of the sphere the interest value is computed in"},
                            {"min_interest_value", 0.45, "minimum interest value of a keypoint (PCL default)"}},
                           [](const semloc::Params& p) -> std::unique_ptr<semloc::Detector> {
                             return std::make_unique<semloc::NarfDetector>(p);
                           }})
