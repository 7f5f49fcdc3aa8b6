#include "semloc/gmm.hpp"

// the products run inside parallel blocks already: no threads of Eigen's own
#define EIGEN_DONT_PARALLELIZE
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "semloc/error.hpp"
#include "semloc/kmeans.hpp"
#include "semloc/parallel.hpp"

namespace semloc {

namespace {

using RowMatD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Stride = Eigen::OuterStride<>;

constexpr std::size_t kBlock = 256;                    // rows per E-step product (fixed: results independent of threads)
constexpr std::size_t kChunkBytes = std::size_t(64) << 20;  // a chunk's rows and responsibilities, about
constexpr std::size_t kSlice = 16;                     // components per M-step product
constexpr double kEps10 = 10.0 * std::numeric_limits<double>::epsilon();  // scikit-learn's nk + 10 eps

// One EM run over n rows of dim floats, in coordinates centred on the data's mean.
class GmmRun {
 public:
  GmmRun(const float* x, std::size_t n, std::size_t dim, std::size_t k) : x_(x), n_(n), d_(dim), k_(k) {
    const std::size_t per_row = 8 * (k_ + 2 * d_);
    std::size_t c = std::max<std::size_t>(kBlock, kChunkBytes / per_row / kBlock * kBlock);
    chunk_ = std::min(c, (n_ + kBlock - 1) / kBlock * kBlock);
    z_.resize(chunk_ * 2 * d_);
    r_.resize(chunk_ * k_);
    ll_.resize(n_);
    w_.resize(k_ * 2 * d_);
    g_.resize(k_);
    s_.resize(k_ * 2 * d_);
    nk_.resize(k_);
  }

  // the data's per-dimension mean (the centre) and the mean over dimensions of the variance
  double measure() {
    mean_.assign(d_, 0.0);
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t j = 0; j < d_; ++j) {
        const float v = x_[i * d_ + j];
        if (!std::isfinite(v))
          throw Error("GMM: descriptor " + std::to_string(i) + " has a value that is not finite");
        mean_[j] += v;
      }
    for (auto& m : mean_) m /= double(n_);
    std::vector<double> var(d_, 0.0);
    for (std::size_t i = 0; i < n_; ++i)
      for (std::size_t j = 0; j < d_; ++j) {
        const double e = double(x_[i * d_ + j]) - mean_[j];
        var[j] += e * e;
      }
    double v = 0;
    for (std::size_t j = 0; j < d_; ++j) v += var[j] / double(n_);
    return v / double(d_);
  }

  // k-means' clusters as the first model (centred)
  void initialize(const float* centroids, double floor) {
    floor_ = floor;
    for (std::size_t c = 0; c < k_ * d_; ++c)
      if (!std::isfinite(centroids[c])) throw Error("GMM: a k-means centroid is not finite");
    std::vector<std::uint32_t> label(n_);
    assignNearest(x_, n_, centroids, k_, d_, label.data());
    std::vector<double> count(k_, 0.0), dev(k_ * d_, 0.0);
    for (std::size_t i = 0; i < n_; ++i) {
      const std::size_t l = label[i];
      count[l] += 1.0;
      for (std::size_t j = 0; j < d_; ++j) {
        const double e = double(x_[i * d_ + j]) - double(centroids[l * d_ + j]);
        dev[l * d_ + j] += e * e;
      }
    }
    weight_.resize(k_);
    mu_.resize(k_ * d_);
    var_.resize(k_ * d_);
    double total = 0;
    for (std::size_t c = 0; c < k_; ++c) total += count[c] + kEps10;
    for (std::size_t c = 0; c < k_; ++c) {
      weight_[c] = (count[c] + kEps10) / total;
      for (std::size_t j = 0; j < d_; ++j) {
        mu_[c * d_ + j] = double(centroids[c * d_ + j]) - mean_[j];
        var_[c * d_ + j] = std::max(count[c] > 0 ? dev[c * d_ + j] / count[c] : 0.0, floor_);
      }
    }
  }

  // E-step over every row: the mean log-likelihood per sample of the current
  // model; with `stats`, also the sufficient statistics of the M-step.
  double pass(bool stats) {
    prepareModel();
    if (stats) {
      std::fill(s_.begin(), s_.end(), 0.0);
      std::fill(nk_.begin(), nk_.end(), 0.0);
    }
    for (std::size_t c0 = 0; c0 < n_; c0 += chunk_) {
      const std::size_t rows = std::min(chunk_, n_ - c0);
      parallelBlocks(rows, kBlock, [&](std::size_t b0, std::size_t b1) { expectBlock(c0, b0, b1); });
      if (stats) accumulate(rows);
    }
    double ll = 0;
    for (std::size_t i = 0; i < n_; ++i) ll += ll_[i];
    return ll / double(n_);
  }

  // the M-step from the statistics of the last pass; variances floored
  void maximize() {
    double total = 0;
    for (std::size_t c = 0; c < k_; ++c) total += nk_[c] + kEps10;
    for (std::size_t c = 0; c < k_; ++c) {
      const double nk = nk_[c] + kEps10;
      weight_[c] = nk / total;
      const double* s = s_.data() + c * 2 * d_;  // [sum r x^2, sum r x]
      for (std::size_t j = 0; j < d_; ++j) {
        const double m = s[d_ + j] / nk;
        mu_[c * d_ + j] = m;
        const double v = s[j] / nk - m * m;
        var_[c * d_ + j] = v > floor_ ? v : floor_;  // also NaN: the floor
      }
    }
  }

  void result(GmmResult& out) const {
    out.k = k_;
    out.dim = d_;
    out.weights = weight_;
    out.variances = var_;
    out.means.resize(k_ * d_);
    for (std::size_t c = 0; c < k_; ++c)
      for (std::size_t j = 0; j < d_; ++j) out.means[c * d_ + j] = mu_[c * d_ + j] + mean_[j];
  }

 private:
  // W = [1/var, -2 mu/var] per component (K x 2D) and the log-normalizers g,
  // so that log p_k(x) = g_k - 0.5 [x^2, x] . W_k
  void prepareModel() {
    const double log2pi = std::log(2.0 * std::numbers::pi);
    for (std::size_t c = 0; c < k_; ++c) {
      double quad = 0, logdet = 0;
      double* w = w_.data() + c * 2 * d_;
      for (std::size_t j = 0; j < d_; ++j) {
        const double v = var_[c * d_ + j], m = mu_[c * d_ + j], p = 1.0 / v;
        w[j] = p;
        w[d_ + j] = -2.0 * m * p;
        quad += m * m * p;
        logdet += std::log(v);
      }
      g_[c] = std::log(weight_[c]) - 0.5 * (double(d_) * log2pi + logdet + quad);
    }
  }

  // rows [c0 + b0, c0 + b1): Z = [x^2, x] (centred), log-densities by one
  // product, then responsibilities by log-sum-exp (in place)
  void expectBlock(std::size_t c0, std::size_t b0, std::size_t b1) {
    const std::size_t b = b1 - b0, D = d_, K = k_;
    double* z = z_.data() + b0 * 2 * D;
    for (std::size_t i = 0; i < b; ++i) {
      const float* xi = x_ + (c0 + b0 + i) * D;
      double* zi = z + i * 2 * D;
      for (std::size_t j = 0; j < D; ++j) {
        const double e = double(xi[j]) - mean_[j];
        zi[j] = e * e;
        zi[D + j] = e;
      }
    }
    double* r = r_.data() + b0 * K;
    Eigen::Map<const RowMatD> Z(z, Eigen::Index(b), Eigen::Index(2 * D));
    Eigen::Map<const RowMatD> W(w_.data(), Eigen::Index(K), Eigen::Index(2 * D));
    Eigen::Map<RowMatD> R(r, Eigen::Index(b), Eigen::Index(K));
    R.noalias() = Z * W.transpose();
    for (std::size_t i = 0; i < b; ++i) {
      double* ri = r + i * K;
      double top = -std::numeric_limits<double>::infinity();
      for (std::size_t c = 0; c < K; ++c) {
        ri[c] = g_[c] - 0.5 * ri[c];
        top = std::max(top, ri[c]);
      }
      double sum = 0;
      for (std::size_t c = 0; c < K; ++c) sum += std::exp(ri[c] - top);
      const double lse = top + std::log(sum);
      for (std::size_t c = 0; c < K; ++c) ri[c] = std::exp(ri[c] - lse);
      ll_[c0 + b0 + i] = lse;
    }
  }

  // the chunk's statistics added to the totals, in chunk order: per slice of
  // components, N_k += sum_i r_ik and [S2, S1]_k += sum_i r_ik [x^2, x]_i
  void accumulate(std::size_t rows) {
    const std::size_t slices = (k_ + kSlice - 1) / kSlice;
    parallelFor(slices, [&](std::size_t s) {
      const std::size_t k0 = s * kSlice, k1 = std::min(k_, k0 + kSlice), ks = k1 - k0;
      for (std::size_t c = k0; c < k1; ++c) {
        double sum = 0;
        for (std::size_t i = 0; i < rows; ++i) sum += r_[i * k_ + c];
        nk_[c] += sum;
      }
      Eigen::Map<const RowMatD, 0, Stride> R(r_.data() + k0, Eigen::Index(rows), Eigen::Index(ks),
                                             Stride(Eigen::Index(k_)));
      Eigen::Map<const RowMatD> Z(z_.data(), Eigen::Index(rows), Eigen::Index(2 * d_));
      Eigen::Map<RowMatD> S(s_.data() + k0 * 2 * d_, Eigen::Index(ks), Eigen::Index(2 * d_));
      S.noalias() += R.transpose() * Z;
    });
  }

  const float* x_;
  const std::size_t n_, d_, k_;
  std::size_t chunk_ = 0;
  double floor_ = 0;
  std::vector<double> mean_;
  std::vector<double> weight_, mu_, var_;  // the model (means centred)
  std::vector<double> z_, r_, ll_;         // a chunk's [x^2, x] and responsibilities; every row's log-likelihood
  std::vector<double> w_, g_;              // the model as the E-step's product reads it
  std::vector<double> s_, nk_;             // the M-step's statistics
};

}  // namespace

GmmResult fitGmm(const float* data, std::size_t n, std::size_t dim, const float* centroids, std::size_t k,
                 const GmmOptions& o) {
  if (k == 0) throw Error("GMM: K must be positive");
  if (dim == 0) throw Error("GMM: the descriptors have dimension 0");
  if (n < k) throw Error("GMM: " + std::to_string(n) + " descriptors cannot fit " + std::to_string(k) + " components");
  if (!(o.variance_floor > 0) || !std::isfinite(o.variance_floor))
    throw Error("GMM: the variance floor must be > 0, got " + std::to_string(o.variance_floor));
  if (!(o.tolerance >= 0)) throw Error("GMM: the tolerance must be >= 0");
  GmmRun run(data, n, dim, k);
  const double spread = run.measure();
  if (!(spread > 0) || !std::isfinite(spread))
    throw Error("GMM: the " + std::to_string(n) + " descriptors have no spread (every one the same)");
  GmmResult res;
  res.floor = o.variance_floor * spread;
  res.samples = n;
  run.initialize(centroids, res.floor);
  res.trace.push_back(run.pass(o.max_iterations > 0));
  for (std::uint32_t it = 1; it <= o.max_iterations; ++it) {
    run.maximize();
    res.iterations = it;
    res.trace.push_back(run.pass(it < o.max_iterations));  // the last pass needs no statistics
    if (std::abs(res.trace[it] - res.trace[it - 1]) < o.tolerance) {
      res.converged = true;
      break;
    }
  }
  res.log_likelihood = res.trace.back();
  run.result(res);
  return res;
}

}  // namespace semloc
