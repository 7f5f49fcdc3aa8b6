// vlad: vector of locally aggregated descriptors (Jegou, Douze, Schmid, Perez,
// "Aggregating local descriptors into a compact image representation", CVPR
// 2010) with intra-normalization (Arandjelovic, Zisserman, "All about VLAD",
// CVPR 2013). Each descriptor's residual to its nearest word (exact:
// assignNearest, ties to the lower index) is summed per word, in double:
//   v_k = sum_{i : nn(x_i) = k} (x_i - c_k)                     (D values per word, K*D in all)
// then signed power  v <- sign(v) |v|^power   (power 0.5: the signed square root; 1: none),
// with intra = true each word's block divided by its L2 norm (blocks of 0 stay 0),
// and the whole vector divided by its L2 norm. Zeros for a frame without
// descriptors. Signed (nonNegative() false): for l2 / linear classifiers, not
// chi-square. docs/encoders.md#vlad.
#include <cmath>
#include <cstdint>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/kmeans.hpp"
#include "semloc/plugins.hpp"
#include "semloc/registry.hpp"
#include "semloc/schema.hpp"

namespace semloc {
namespace {

class Vlad final : public Encoder {
 public:
  explicit Vlad(const Params& p) : power_(p.num("power")), intra_(p.flag("intra")) {
    if (!(power_ > 0)) throw Error("encoder vlad: power must be > 0");
  }
  void prepare(const Dictionary& dict) override { dict_ = &dict; }
  std::size_t dim() const override { return dict_ ? std::size_t(dict_->k) * dict_->dim : 0; }
  bool nonNegative() const override { return false; }

  void encode(const float* x, std::size_t rows, float* out) const override {
    if (!dict_) throw Error("encoder vlad: encode before prepare");
    const std::size_t k = dict_->k, d = dict_->dim;
    std::vector<std::uint32_t> label(rows);
    assignNearest(x, rows, dict_->centroids.data(), k, d, label.data());
    std::vector<double> v(k * d, 0.0);
    for (std::size_t i = 0; i < rows; ++i) {
      const float* c = dict_->centroids.data() + std::size_t(label[i]) * d;
      double* vk = v.data() + std::size_t(label[i]) * d;
      for (std::size_t j = 0; j < d; ++j) vk[j] += double(x[i * d + j]) - double(c[j]);
    }
    if (power_ != 1.0)
      for (auto& t : v) t = std::copysign(std::pow(std::fabs(t), power_), t);
    if (intra_)
      for (std::size_t c = 0; c < k; ++c) {
        double ss = 0;
        for (std::size_t j = 0; j < d; ++j) ss += v[c * d + j] * v[c * d + j];
        if (ss > 0) {
          const double inv = 1.0 / std::sqrt(ss);
          for (std::size_t j = 0; j < d; ++j) v[c * d + j] *= inv;
        }
      }
    double ss = 0;
    for (double t : v) ss += t * t;
    const double inv = ss > 0 ? 1.0 / std::sqrt(ss) : 0.0;
    for (std::size_t j = 0; j < k * d; ++j) out[j] = static_cast<float>(v[j] * inv);
  }

 private:
  const Dictionary* dict_ = nullptr;
  double power_;
  bool intra_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Encoder, {"vlad",
                          "VLAD: residuals to the nearest word summed per word, signed power, per-word L2 "
                          "(intra-normalization), global L2 (K*D wide, signed)",
                          {{"power", 0.5, "signed power of every component (0.5 = signed square root, 1 = none)", 0.0},
                           {"intra", true, "L2-normalize each word's block before the global L2 (Arandjelovic & "
                                           "Zisserman 2013)"}},
                          [](const semloc::Params& p) -> std::unique_ptr<semloc::Encoder> {
                            return std::make_unique<semloc::Vlad>(p);
                          }});
