// bow: hard assignment (Sivic & Zisserman, "Video Google", ICCV 2003; Csurka
// et al., "Visual categorization with bags of keypoints", ECCV 2004 workshop):
// each descriptor votes 1 for its nearest word (squared L2, exact: assignNearest,
// ties to the lower index), the counts divided by the frame's descriptors
//   h_k = |{i : nn(x_i) = k}| / n,  computed as float(double(count) / double(n)).
// K wide; zeros for a frame without descriptors. The default encoder: its
// histograms are the ones encode wrote before encoders were plug-ins, float
// for float. docs/encoders.md#bow.
#include <cstdint>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/kmeans.hpp"
#include "semloc/plugins.hpp"
#include "semloc/registry.hpp"
#include "semloc/schema.hpp"

namespace semloc {
namespace {

class Bow final : public Encoder {
 public:
  void prepare(const Dictionary& dict) override { dict_ = &dict; }
  std::size_t dim() const override { return dict_ ? dict_->k : 0; }
  void encode(const float* x, std::size_t rows, float* out) const override {
    if (!dict_) throw Error("encoder bow: encode before prepare");
    const std::size_t k = dict_->k;
    std::vector<std::uint32_t> label(rows);
    assignNearest(x, rows, dict_->centroids.data(), k, dict_->dim, label.data());
    std::vector<std::uint64_t> count(k, 0);
    for (auto l : label) ++count[l];
    for (std::size_t c = 0; c < k; ++c) out[c] = rows ? static_cast<float>(double(count[c]) / double(rows)) : 0.f;
  }

 private:
  const Dictionary* dict_ = nullptr;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Encoder, {"bow",
                          "hard assignment: L1-normalized counts of the descriptors' nearest words (K wide)",
                          {},
                          [](const semloc::Params&) -> std::unique_ptr<semloc::Encoder> {
                            return std::make_unique<semloc::Bow>();
                          }});
