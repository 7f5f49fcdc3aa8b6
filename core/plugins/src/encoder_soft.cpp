// soft: kernel codebook, "codeword uncertainty" (van Gemert, Veenman,
// Smeulders, Geusebroek, "Visual Word Ambiguity", IEEE TPAMI 32(7), 2010;
// van Gemert, Geusebroek, Veenman, Smeulders, "Kernel Codebooks for Scene
// Categorization", ECCV 2008). Descriptor x_i votes for its `knn` nearest words
// N_i (exact squared L2 distances d_ik, computed in double; ties to the lower
// index), each with the Gaussian kernel normalized over those words:
//   u_ik = exp(-d_ik^2 / (2 sigma^2)) / sum_{j in N_i} exp(-d_ij^2 / (2 sigma^2))   (k in N_i, else 0)
// (computed as exp(-(d_ik^2 - min_j d_ij^2) / (2 sigma^2)), the same ratio without
// underflow), h_k = sum_i u_ik, and h divided by its sum (L1). K wide; zeros for
// a frame without descriptors. knn = 1 is bow's hard assignment.
// sigma = 0 (default): chosen in prepare() from the dictionary alone, the
// median over the words of the distance to the nearest other word (the median
// of K values: the mean of the two middle ones when K is even), so the kernel
// spans about one inter-word spacing. docs/encoders.md#soft.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/plugins.hpp"
#include "semloc/registry.hpp"
#include "semloc/schema.hpp"

namespace semloc {
namespace {

// squared L2 in double (4 lanes, fixed order): every float difference exact
double sqdist(const float* a, const float* b, std::size_t d) {
  double acc[4] = {0, 0, 0, 0};
  std::size_t j = 0;
  for (; j + 4 <= d; j += 4)
    for (std::size_t l = 0; l < 4; ++l) {
      const double t = double(a[j + l]) - double(b[j + l]);
      acc[l] += t * t;
    }
  double tail = 0;
  for (; j < d; ++j) {
    const double t = double(a[j]) - double(b[j]);
    tail += t * t;
  }
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + tail;
}

class Soft final : public Encoder {
 public:
  explicit Soft(const Params& p) : knn_(static_cast<std::size_t>(p.integer("knn"))), sigma_(p.num("sigma")) {
    if (p.integer("knn") < 1) throw Error("encoder soft: knn must be >= 1");
  }

  void prepare(const Dictionary& dict) override {
    dict_ = &dict;
    const std::size_t k = dict.k, d = dict.dim;
    if (sigma_ == 0 && k >= 2) {
      std::vector<double> nearest(k);
      for (std::size_t a = 0; a < k; ++a) {
        double best = INFINITY;
        for (std::size_t b = 0; b < k; ++b)
          if (b != a) best = std::min(best, sqdist(dict.centroids.data() + a * d, dict.centroids.data() + b * d, d));
        nearest[a] = std::sqrt(best);
      }
      std::sort(nearest.begin(), nearest.end());
      sigma_ = k % 2 ? nearest[k / 2] : 0.5 * (nearest[k / 2 - 1] + nearest[k / 2]);
      if (!(sigma_ > 0))
        throw Error("encoder soft: the dictionary's median distance between nearest words is 0 (repeated "
                    "words): give sigma");
    } else if (sigma_ == 0) {
      sigma_ = 1;  // one word: every vote goes to it whatever sigma
    }
  }
  std::size_t dim() const override { return dict_ ? dict_->k : 0; }
  double sigma() const { return sigma_; }

  void encode(const float* x, std::size_t rows, float* out) const override {
    if (!dict_) throw Error("encoder soft: encode before prepare");
    const std::size_t k = dict_->k, d = dict_->dim, m = std::min(knn_, k);
    const double inv = 1.0 / (2.0 * sigma_ * sigma_);
    std::vector<double> h(k, 0.0), dist(k), w(m);
    std::vector<std::size_t> idx(k);
    for (std::size_t i = 0; i < rows; ++i) {
      const float* xi = x + i * d;
      for (std::size_t c = 0; c < k; ++c) dist[c] = sqdist(xi, dict_->centroids.data() + c * d, d);
      std::iota(idx.begin(), idx.end(), std::size_t{0});
      std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(m), idx.end(),
                        [&](std::size_t a, std::size_t b) { return dist[a] != dist[b] ? dist[a] < dist[b] : a < b; });
      const double d0 = dist[idx[0]];
      double s = 0;
      for (std::size_t j = 0; j < m; ++j) s += (w[j] = std::exp(-(dist[idx[j]] - d0) * inv));
      for (std::size_t j = 0; j < m; ++j) h[idx[j]] += w[j] / s;
    }
    double total = 0;
    for (double v : h) total += v;
    for (std::size_t c = 0; c < k; ++c) out[c] = total > 0 ? static_cast<float>(h[c] / total) : 0.f;
  }

 private:
  const Dictionary* dict_ = nullptr;
  std::size_t knn_;
  double sigma_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Encoder, {"soft",
                          "kernel codebook (codeword uncertainty): each descriptor's Gaussian votes for its knn "
                          "nearest words, normalized per descriptor, summed, L1-normalized (K wide)",
                          {{"knn", 5, "nearest words each descriptor votes for (capped at K)", 1},
                           {"sigma", 0.0,
                            "kernel width (descriptor units); 0 = the median over the words of the distance to "
                            "the nearest other word",
                            0.0}},
                          [](const semloc::Params& p) -> std::unique_ptr<semloc::Encoder> {
                            return std::make_unique<semloc::Soft>(p);
                          }});
