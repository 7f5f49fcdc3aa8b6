// Feature "narf": NARF descriptors (pcl::Narf, 36 values) on the frame's
// planar range image, at the keypoints' pixels. Invalid keypoints give none
// (dropped); in rotation-invariant mode one keypoint can give several (one per
// dominant orientation): each descriptor records the keypoint it came from.
#include <pcl/features/narf.h>

#include <memory>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/parallel.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace {

class NarfFeature final : public Feature {
 public:
  explicit NarfFeature(const Params& p)
      : support_(checkedPositive(p, "support_size", "feature narf")), rotation_invariant_(p.flag("rotation_invariant")) {}

  int dim() const override { return 36; }
  bool needsNormals() const override { return false; }  // works on the range image
  void prepare() override { prepareRangeImageTables(); }

  FeatureOutput compute(const FeatureInput& in) const override {
    FeatureOutput out;
    const auto& kps = in.keypoints;
    if (kps.size() == 0) return out;
    const Cloud& c = *in.frame.cloud;
    if (c.height < 2) fail(in.frame.path, "feature narf needs an organized cloud");
    auto ri = makeRangeImage(in.frame);
    // Keypoints in parallel blocks: each keypoint's descriptors go to its own
    // slot (the range image is only read), then the slots are concatenated in
    // keypoint order, so the output does not depend on the thread count.
    struct Slot {
      std::vector<float> values;  // 36 per descriptor
      bool dropped = false;
    };
    std::vector<Slot> slots(kps.size());
    parallelBlocks(kps.size(), 64, [&](std::size_t a, std::size_t b) {
      std::vector<pcl::Narf*> list;
      for (std::size_t i = a; i < b; ++i) {
        Slot& s = slots[i];
        float x, y;
        const auto idx = kps.index[i];
        if (idx >= 0 && static_cast<std::size_t>(idx) < c.size()) {
          x = static_cast<float>(idx % c.width);
          y = static_cast<float>(idx / c.width);
        } else {
          const Eigen::Vector3f p(kps.xyz[3 * i], kps.xyz[3 * i + 1], kps.xyz[3 * i + 2]);
          if (!p.allFinite()) {
            s.dropped = true;
            continue;
          }
          ri->getImagePoint(p, x, y);
        }
        list.clear();
        pcl::Narf::extractFromRangeImageAndAddToList(*ri, x, y, 36, static_cast<float>(support_), rotation_invariant_,
                                                     list);
        std::vector<std::unique_ptr<pcl::Narf>> owned(list.begin(), list.end());
        for (const auto& n : owned) {
          if (n->getDescriptorSize() != 36 || !allFinite(n->getDescriptor(), 36)) continue;
          s.values.insert(s.values.end(), n->getDescriptor(), n->getDescriptor() + 36);
        }
        s.dropped = s.values.empty();
      }
    });
    for (std::size_t i = 0; i < kps.size(); ++i) {
      const Slot& s = slots[i];
      if (s.dropped) {
        ++out.dropped;
        continue;
      }
      out.values.insert(out.values.end(), s.values.begin(), s.values.end());
      out.keypoint.insert(out.keypoint.end(), s.values.size() / 36, static_cast<std::int64_t>(i));
    }
    return out;
  }

 private:
  double support_;
  bool rotation_invariant_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Feature, {"narf",
                          "NARF descriptor (pcl::Narf), 36 values, on the frame's planar range image",
                          {{"support_size", 0.20, "diameter in metres of the descriptor's support"},
                           {"rotation_invariant", true,
                            "rotation-invariant mode: one descriptor per dominant orientation (several per "
                            "keypoint possible)"}},
                          [](const semloc::Params& p) -> std::unique_ptr<semloc::Feature> {
                            return std::make_unique<semloc::NarfFeature>(p);
                          }})
