#include "semloc/gmm.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>

#include "semloc/error.hpp"
#include "semloc/kmeans.hpp"
#include "test_support.hpp"

using namespace semloc;
using namespace semloc::test;

namespace {

// n rows of dim floats from `centres` overlapping Gaussians (stddev per centre
// and dimension drawn in [0.5, 1.5]), offset by 3 so the data are not centred
std::vector<float> mixture(std::size_t n, std::size_t dim, std::size_t centres, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.f, 2.f), s(0.5f, 1.5f);
  std::vector<float> c(centres * dim), sd(centres * dim);
  for (auto& v : c) v = u(rng);
  for (auto& v : sd) v = s(rng);
  std::normal_distribution<float> nd(0.f, 1.f);
  std::vector<float> x(n * dim);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t m = i % centres;
    for (std::size_t j = 0; j < dim; ++j) x[i * dim + j] = 3.f + c[m * dim + j] + sd[m * dim + j] * nd(rng);
  }
  return x;
}

std::vector<float> centroidsOf(const std::vector<float>& x, std::size_t dim, std::uint32_t k) {
  KMeansOptions o;
  o.k = k;
  o.seed = 7;
  return kmeans(x.data(), x.size() / dim, dim, o).centroids;
}

template <class T>
void writeRaw(const std::string& path, const std::vector<T>& v) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(T)));
}

std::vector<double> readRaw(const std::string& path, std::size_t n) {
  std::vector<double> v(n);
  std::ifstream f(path, std::ios::binary);
  f.read(reinterpret_cast<char*>(v.data()), std::streamsize(n * sizeof(double)));
  EXPECT_TRUE(f.good()) << path;
  return v;
}

double maxRelDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double scale = 0, diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    scale = std::max(scale, std::abs(b[i]));
    diff = std::max(diff, std::abs(a[i] - b[i]));
  }
  return diff / scale;
}

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

// Each EM step is scikit-learn's: from the same initialization, N iterations
// of fitGmm and of GaussianMixture(covariance_type='diag', reg_covar=0) give
// the same weights, means and variances (to 1e-9 relative: both compute in
// double, in other orders) and the same log-likelihoods. The data keep every
// variance above the floor, where flooring and reg_covar = 0 agree.
TEST(Gmm, EveryIterationIsScikitLearnsEmStep) {
  const std::size_t n = 1500, dim = 6;
  const std::uint32_t k = 5;
  const auto x = mixture(n, dim, 4, 11);  // 5 components for 4 overlapping blobs: EM has work to do
  const auto c = centroidsOf(x, dim, k);
  GmmOptions o;
  o.variance_floor = 1e-6;
  o.tolerance = 0;
  o.max_iterations = 0;
  const GmmResult init = fitGmm(x.data(), n, dim, c.data(), k, o);
  ASSERT_EQ(init.iterations, 0u);
  TempDir d("gmm");
  writeRaw(d / "x.f32", x);
  writeRaw(d / "w0.f64", init.weights);
  writeRaw(d / "m0.f64", init.means);
  writeRaw(d / "v0.f64", init.variances);
  writeText(d / "meta.json", "{\"n\":" + std::to_string(n) + ",\"dim\":" + std::to_string(dim) + ",\"k\":" +
                                 std::to_string(k) + "}");
  auto r = run("/usr/bin/python3 " + sourceDir() + "/tests/core/learn/gmm_sklearn.py " + d.path().string() +
               " 1 8 2>&1");
  if (r.exit_code == 77) GTEST_SKIP() << "scikit-learn is not installed";
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (std::uint32_t iters : {1u, 8u}) {
    const std::string sfx = "-" + std::to_string(iters) + ".f64";
    o.max_iterations = iters;
    const GmmResult g = fitGmm(x.data(), n, dim, c.data(), k, o);
    ASSERT_EQ(g.iterations, iters);
    EXPECT_FALSE(g.converged);
    const auto w = readRaw(d / ("sk_w" + sfx), k), m = readRaw(d / ("sk_m" + sfx), k * dim),
               v = readRaw(d / ("sk_v" + sfx), k * dim), ll = readRaw(d / ("sk_ll" + sfx), 2);
    std::cout << iters << " iterations: largest relative difference to scikit-learn: weights "
              << maxRelDiff(g.weights, w) << ", means " << maxRelDiff(g.means, m) << ", variances "
              << maxRelDiff(g.variances, v) << "; log-likelihood " << g.log_likelihood << " vs " << ll[1] << "\n";
    EXPECT_LT(maxRelDiff(g.weights, w), 1e-9) << iters << " iterations";
    EXPECT_LT(maxRelDiff(g.means, m), 1e-9) << iters << " iterations";
    EXPECT_LT(maxRelDiff(g.variances, v), 1e-9) << iters << " iterations";
    // lower_bound_ is the log-likelihood before the last M-step; score(X) the result's
    ASSERT_EQ(g.trace.size(), iters + 1u);
    EXPECT_NEAR(g.trace[iters - 1], ll[0], 1e-9 * std::abs(ll[0])) << iters << " iterations";
    EXPECT_NEAR(g.log_likelihood, ll[1], 1e-9 * std::abs(ll[1])) << iters << " iterations";
    EXPECT_GT(*std::min_element(g.variances.begin(), g.variances.end()), 10 * g.floor) << "the floor must not bind here";
    if (iters == 8) EXPECT_GT(maxRelDiff(g.means, init.means), 1e-3) << "EM must have moved the means";
  }
}

// The initialization is k-means': means = centroids, weights = cluster sizes
// / n, variances = each cluster's mean squared deviation from its centroid.
TEST(Gmm, StartsFromTheKMeansClusters) {
  const std::size_t n = 600, dim = 4;
  const std::uint32_t k = 3;
  const auto x = mixture(n, dim, 3, 5);
  const auto c = centroidsOf(x, dim, k);
  GmmOptions o;
  o.max_iterations = 0;
  const GmmResult g = fitGmm(x.data(), n, dim, c.data(), k, o);
  std::vector<double> count(k, 0), dev(k * dim, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto l = nearestCentroid(x.data() + i * dim, c.data(), k, dim);
    count[l] += 1;
    for (std::size_t j = 0; j < dim; ++j) dev[l * dim + j] += std::pow(double(x[i * dim + j]) - c[l * dim + j], 2);
  }
  for (std::size_t l = 0; l < k; ++l) {
    EXPECT_NEAR(g.weights[l], count[l] / double(n), 1e-12);
    for (std::size_t j = 0; j < dim; ++j) {
      EXPECT_NEAR(g.means[l * dim + j], c[l * dim + j], 1e-12);
      EXPECT_NEAR(g.variances[l * dim + j], std::max(dev[l * dim + j] / count[l], g.floor), 1e-9);
    }
  }
  EXPECT_EQ(g.trace.size(), 1u);
  EXPECT_EQ(g.log_likelihood, g.trace[0]);
}

// EM with floored variances is still EM: the log-likelihood never decreases,
// also when the floor binds (a constant dimension, duplicated points) and
// every variance stays at least the floor (variance_floor x the data's mean
// variance). The tolerance stops it once the gain per sample is below it.
TEST(Gmm, LogLikelihoodNeverDecreasesAndTheFloorHolds) {
  const std::size_t dim = 5;
  auto x = mixture(800, dim, 6, 3);
  for (std::size_t i = 0; i < 800; ++i) x[i * dim + 4] = 1.f;      // a constant dimension
  for (std::size_t i = 0; i < 60; ++i)                              // 60 copies of one point
    x.insert(x.end(), x.begin(), x.begin() + dim);
  const std::size_t n = x.size() / dim;
  const std::uint32_t k = 8;
  const auto c = centroidsOf(x, dim, k);
  GmmOptions o;
  o.max_iterations = 60;
  o.tolerance = 0;
  o.variance_floor = 1e-3;
  const GmmResult g = fitGmm(x.data(), n, dim, c.data(), k, o);
  ASSERT_EQ(g.trace.size(), 61u);
  for (std::size_t t = 1; t < g.trace.size(); ++t)
    EXPECT_GE(g.trace[t], g.trace[t - 1] - 1e-12 * std::abs(g.trace[t - 1])) << "iteration " << t;
  EXPECT_GT(g.trace.back(), g.trace.front() + 0.01);
  // the floor: 1e-3 x the mean over dimensions of the data's variance
  std::vector<double> mean(dim, 0), var(dim, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < dim; ++j) mean[j] += x[i * dim + j] / double(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < dim; ++j) var[j] += std::pow(x[i * dim + j] - mean[j], 2) / double(n);
  double v = 0;
  for (double e : var) v += e / dim;
  EXPECT_NEAR(g.floor, 1e-3 * v, 1e-12 * v);
  std::size_t at_floor = 0;
  for (double e : g.variances) {
    EXPECT_GE(e, g.floor);
    at_floor += e == g.floor;
  }
  EXPECT_GE(at_floor, std::size_t(k)) << "the constant dimension is at the floor in every component";
  double sum = 0;
  for (double w : g.weights) sum += w;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  // with a tolerance: stops early, converged, and the last gain is below it
  o.tolerance = 1e-3;
  const GmmResult t = fitGmm(x.data(), n, dim, c.data(), k, o);
  EXPECT_TRUE(t.converged);
  EXPECT_LT(t.iterations, 60u);
  EXPECT_LT(std::abs(t.trace.back() - t.trace[t.trace.size() - 2]), 1e-3);
  for (std::size_t i = 0; i + 1 < t.trace.size(); ++i) EXPECT_EQ(t.trace[i], g.trace[i]) << "the same steps";
}

// The same bytes whatever the thread count, on data that spans two chunks of
// the E-step (a PFHRGB-like width: 250 dimensions, K = 64, 16,000 rows).
TEST(Gmm, SameResultWhateverTheThreadCount) {
  const std::size_t n = 16000, dim = 250;
  const std::uint32_t k = 64;
  const auto x = mixture(n, dim, 20, 9);
  std::vector<float> c(x.begin(), x.begin() + k * dim);  // any k rows will do as centroids here
  GmmOptions o;
  o.max_iterations = 2;
  o.tolerance = 0;
  GmmResult one, two;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    one = fitGmm(x.data(), n, dim, c.data(), k, o);
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    two = fitGmm(x.data(), n, dim, c.data(), k, o);
  }
  EXPECT_TRUE(sameBits(one.weights, two.weights));
  EXPECT_TRUE(sameBits(one.means, two.means));
  EXPECT_TRUE(sameBits(one.variances, two.variances));
  EXPECT_TRUE(sameBits(one.trace, two.trace));
  EXPECT_GT(one.trace[2], one.trace[0]);
}

TEST(Gmm, RefusesWhatItCannotFit) {
  const std::size_t dim = 3;
  auto x = mixture(50, dim, 2, 1);
  const auto c = centroidsOf(x, dim, 2);
  GmmOptions o;
  EXPECT_NE(errorOf([&] { fitGmm(x.data(), 1, dim, c.data(), 2, o); }).find("cannot fit 2 components"),
            std::string::npos);
  o.variance_floor = 0;
  EXPECT_NE(errorOf([&] { fitGmm(x.data(), 50, dim, c.data(), 2, o); }).find("variance floor must be > 0"),
            std::string::npos);
  o = {};
  std::vector<float> same(50 * dim, 2.f);
  EXPECT_NE(errorOf([&] { fitGmm(same.data(), 50, dim, same.data(), 2, o); }).find("no spread"), std::string::npos);
  x[7] = std::nanf("");
  EXPECT_NE(errorOf([&] { fitGmm(x.data(), 50, dim, c.data(), 2, o); }).find("not finite"), std::string::npos);
}
