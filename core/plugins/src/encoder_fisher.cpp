// fisher: the improved Fisher vector of a frame's descriptors against the
// dictionary's diagonal GMM (cluster --gmm), after Perronnin, Sanchez and
// Mensink, "Improving the Fisher Kernel for Large-Scale Image
// Classification", ECCV 2010 (and VLFeat's vl_fisher_encode, same layout).
//
// For descriptors x_1..x_N, weights w_k, means mu_k, variances sigma_k^2:
//   gamma_ik = w_k N(x_i; mu_k, sigma_k^2) / sum_c w_c N(x_i; mu_c, sigma_c^2)   (log-sum-exp)
//   (set to 0 when below min_posterior; not renormalized)
//   u_k = 1 / (N sqrt(w_k))   sum_i gamma_ik (x_i - mu_k) / sigma_k
//   v_k = 1 / (N sqrt(2 w_k)) sum_i gamma_ik [(x_i - mu_k)^2 / sigma_k^2 - 1]
// (elementwise over the D dimensions), the encoding [u_1..u_K, v_1..v_K]
// (2 K D values: every mean gradient, then every variance gradient), then
// z -> sign(z) |z|^power and division by the L2 norm (when not 0). Signed:
// for a linear classifier. N = 0 gives zeros.
//
// Everything in double, serially per frame, in a fixed order: the bytes do
// not depend on the thread count.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/plugins.hpp"
#include "semloc/registry.hpp"
#include "semloc/schema.hpp"

namespace semloc {
namespace {

// sum_j ((x_j - m_j) s_j)^2 in 4 independent lanes summed in a fixed order
inline double whitenedSq(const float* x, const double* m, const double* s, std::size_t d) {
  double acc[4] = {0, 0, 0, 0};
  std::size_t j = 0;
  for (; j + 4 <= d; j += 4)
    for (std::size_t l = 0; l < 4; ++l) {
      const double e = (double(x[j + l]) - m[j + l]) * s[j + l];
      acc[l] += e * e;
    }
  double tail = 0;
  for (; j < d; ++j) {
    const double e = (double(x[j]) - m[j]) * s[j];
    tail += e * e;
  }
  return (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail;
}

class Fisher final : public Encoder {
 public:
  explicit Fisher(const Params& p) : power_(p.num("power")), min_posterior_(p.num("min_posterior")) {
    if (!(power_ > 0 && power_ <= 1)) throw Error("encoder fisher: power must be in (0, 1], got " + std::to_string(power_));
    if (!(min_posterior_ >= 0 && min_posterior_ < 1))
      throw Error("encoder fisher: min_posterior must be in [0, 1), got " + std::to_string(min_posterior_));
  }

  void prepare(const Dictionary& dict) override {
    if (!dict.gmm)
      throw Error("encoder fisher: the dictionary has no GMM (run cluster with --gmm to make one)");
    const auto& g = *dict.gmm;
    k_ = dict.k;
    d_ = dict.dim;
    if (k_ == 0 || d_ == 0 || g.weights.size() != k_ || g.means.size() != k_ * d_ || g.variances.size() != k_ * d_)
      throw Error("encoder fisher: the dictionary's GMM does not have k = " + std::to_string(k_) + " components of dim " +
                  std::to_string(d_));
    mean_.resize(k_ * d_);
    isd_.resize(k_ * d_);
    logw_.resize(k_);
    uscale_.resize(k_);
    vscale_.resize(k_);
    for (std::size_t c = 0; c < k_; ++c) {
      const double w = g.weights[c];
      if (!(w > 0)) throw Error("encoder fisher: GMM component " + std::to_string(c) + " has weight " + std::to_string(w));
      double logdet = 0;
      for (std::size_t j = 0; j < d_; ++j) {
        const double v = g.variances[c * d_ + j];
        if (!(v > 0)) throw Error("encoder fisher: GMM component " + std::to_string(c) + " has a variance that is not > 0");
        mean_[c * d_ + j] = g.means[c * d_ + j];
        isd_[c * d_ + j] = 1.0 / std::sqrt(v);
        logdet += std::log(v);
      }
      logw_[c] = std::log(w) - 0.5 * logdet;  // the constant D log(2 pi) / 2 cancels in the posteriors
      uscale_[c] = 1.0 / std::sqrt(w);
      vscale_[c] = 1.0 / std::sqrt(2.0 * w);
    }
  }

  std::size_t dim() const override { return 2 * k_ * d_; }
  bool nonNegative() const override { return false; }
  bool needsGmm() const override { return true; }

  void encode(const float* x, std::size_t rows, float* out) const override {
    const std::size_t K = k_, D = d_, n = 2 * K * D;
    if (n == 0) throw Error("encoder fisher: encode before prepare");
    std::fill(out, out + n, 0.f);
    if (rows == 0) return;
    // posteriors, row by row
    std::vector<double> post(rows * K);
    for (std::size_t i = 0; i < rows; ++i) {
      const float* xi = x + i * D;
      double* p = post.data() + i * K;
      double top = -std::numeric_limits<double>::infinity();
      for (std::size_t c = 0; c < K; ++c) {
        p[c] = logw_[c] - 0.5 * whitenedSq(xi, mean_.data() + c * D, isd_.data() + c * D, D);
        top = std::max(top, p[c]);
      }
      double sum = 0;
      for (std::size_t c = 0; c < K; ++c) sum += std::exp(p[c] - top);
      const double lse = top + std::log(sum);
      if (!std::isfinite(lse)) throw Error("encoder fisher: descriptor " + std::to_string(i) + " is not finite");
      for (std::size_t c = 0; c < K; ++c) {
        const double q = std::exp(p[c] - lse);
        p[c] = q < min_posterior_ ? 0.0 : q;
      }
    }
    // gradients, component by component
    std::vector<double> enc(n, 0.0);
    for (std::size_t c = 0; c < K; ++c) {
      double* u = enc.data() + c * D;
      double* v = enc.data() + K * D + c * D;
      const double* m = mean_.data() + c * D;
      const double* s = isd_.data() + c * D;
      for (std::size_t i = 0; i < rows; ++i) {
        const double g = post[i * K + c];
        if (g == 0) continue;
        const float* xi = x + i * D;
        for (std::size_t j = 0; j < D; ++j) {
          const double e = (double(xi[j]) - m[j]) * s[j];
          u[j] += g * e;
          v[j] += g * (e * e - 1.0);
        }
      }
      const double su = uscale_[c] / double(rows), sv = vscale_[c] / double(rows);
      for (std::size_t j = 0; j < D; ++j) {
        u[j] *= su;
        v[j] *= sv;
      }
    }
    // power and L2 normalization
    double norm = 0;
    for (auto& z : enc) {
      if (power_ != 1.0) z = z < 0 ? -std::pow(-z, power_) : std::pow(z, power_);
      norm += z * z;
    }
    norm = std::sqrt(norm);
    const double inv = norm > 0 ? 1.0 / norm : 0.0;
    for (std::size_t t = 0; t < n; ++t) out[t] = static_cast<float>(enc[t] * inv);
  }

 private:
  double power_, min_posterior_;
  std::size_t k_ = 0, d_ = 0;
  std::vector<double> mean_, isd_, logw_, uscale_, vscale_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Encoder,
                {"fisher",
                 "improved Fisher vector (Perronnin et al. 2010) against the dictionary's diagonal GMM "
                 "(cluster --gmm): mean and variance gradients, 2 K D values, power + L2 normalized",
                 {{"power", 0.5, "power normalization sign(z)|z|^power (1 = none)", 1e-6},
                  {"min_posterior", 0.0, "posteriors below this count as 0 (0 = keep all)", 0.0}},
                 [](const semloc::Params& p) { return std::make_unique<semloc::Fisher>(p); }});
