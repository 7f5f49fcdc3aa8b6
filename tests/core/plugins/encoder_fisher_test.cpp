// The fisher encoder through its registry entry: the formulas checked by hand
// on one Gaussian, and against an independent numpy implementation on a small
// GMM; its refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <random>

#include "semloc/error.hpp"
#include "semloc/plugins.hpp"
#include "semloc/schema.hpp"
#include "test_support.hpp"

using namespace semloc;
using namespace semloc::test;

namespace {

std::unique_ptr<Encoder> makeFisher(const std::vector<std::string>& params = {}) {
  const auto& info = EncoderRegistry::instance().get("fisher");
  return info.make(resolveParams(info.params, params, "encoder fisher"));
}

Dictionary gmmDictionary(std::uint32_t k, std::uint32_t dim, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f), s(0.2f, 1.5f), w(0.2f, 1.f);
  Dictionary d;
  d.k = k;
  d.dim = dim;
  d.centroids.resize(k * dim);
  for (auto& c : d.centroids) c = u(rng);
  DictionaryGmm& g = d.gmm.emplace();
  g.means = d.centroids;
  g.variances.resize(k * dim);
  for (auto& v : g.variances) v = s(rng);
  g.weights.resize(k);
  double sum = 0;
  for (auto& x : g.weights) sum += x = w(rng);
  for (auto& x : g.weights) x = static_cast<float>(x / sum);
  return d;
}

std::vector<float> encodeWith(const Encoder& e, const std::vector<float>& x, std::size_t dim) {
  std::vector<float> out(e.dim(), -7.f);
  e.encode(x.data(), x.size() / dim, out.data());
  return out;
}

template <class T>
void writeRaw(const std::string& path, const std::vector<T>& v) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(T)));
}

}  // namespace

// K = 1, D = 1, w = 1, mu = 0, sigma = 1, x = {1, -1, 2}: gamma = 1,
// u = (1 - 1 + 2) / 3, v = ((1-1) + (1-1) + (4-1)) / (3 sqrt 2); then
// (power 1) divided by the norm; power 0.5: the signed square roots first.
TEST(EncoderFisher, OneGaussianByHand) {
  Dictionary d;
  d.k = 1;
  d.dim = 1;
  d.centroids = {0.f};
  d.gmm = DictionaryGmm{{1.f}, {0.f}, {1.f}};
  const std::vector<float> x = {1.f, -1.f, 2.f};
  const double u = 2.0 / 3.0, v = 1.0 / std::sqrt(2.0);
  auto lin = makeFisher({"power=1"});
  lin->prepare(d);
  ASSERT_EQ(lin->dim(), 2u);
  EXPECT_FALSE(lin->nonNegative());
  auto a = encodeWith(*lin, x, 1);
  EXPECT_NEAR(a[0], u / std::hypot(u, v), 1e-6);
  EXPECT_NEAR(a[1], v / std::hypot(u, v), 1e-6);
  auto sq = makeFisher();  // power 0.5 by default
  sq->prepare(d);
  auto b = encodeWith(*sq, {-1.f, 1.f, -2.f}, 1);  // mirrored: u < 0, v the same
  const double su = std::sqrt(u), sv = std::sqrt(v);
  EXPECT_NEAR(b[0], -su / std::hypot(su, sv), 1e-6);
  EXPECT_NEAR(b[1], sv / std::hypot(su, sv), 1e-6);
  auto z = encodeWith(*sq, {}, 1);
  EXPECT_EQ(z, std::vector<float>(2, 0.f)) << "no descriptors: zeros";
}

// The same numbers as a numpy implementation of the formulas (full Gaussian
// densities, posteriors by softmax, einsum gradients), to float precision,
// with and without power normalization and posterior thresholding.
TEST(EncoderFisher, AgreesWithNumpy) {
  const std::uint32_t k = 6, dim = 5;
  const Dictionary d = gmmDictionary(k, dim, 3);
  std::mt19937 rng(4);
  std::normal_distribution<float> nd(0.f, 1.f);
  std::vector<float> x(40 * dim);
  for (auto& v : x) v = nd(rng);
  TempDir t("fisher");
  writeRaw(t / "x.f32", x);
  writeRaw(t / "w.f32", d.gmm->weights);
  writeRaw(t / "m.f32", d.gmm->means);
  writeRaw(t / "v.f32", d.gmm->variances);
  writeText(t / "meta.json", "{\"n\":40,\"dim\":5,\"k\":6}");
  std::size_t thresholded = 0;
  for (const auto& [power, minp] : {std::pair{"0.5", "0"}, std::pair{"1", "0"}, std::pair{"0.3", "0.05"}}) {
    auto r = run("/usr/bin/python3 " + sourceDir() + "/tests/core/plugins/fisher_numpy.py " + t.path().string() + " " +
                 power + " " + minp + " 2>&1");
    if (r.exit_code != 0 && r.output.find("No module named 'numpy'") != std::string::npos)
      GTEST_SKIP() << "numpy is not installed";
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::vector<double> ref(2 * k * dim);
    std::ifstream f(t / "fv.f64", std::ios::binary);
    f.read(reinterpret_cast<char*>(ref.data()), std::streamsize(ref.size() * sizeof(double)));
    ASSERT_TRUE(f.good());
    auto e = makeFisher({std::string("power=") + power, std::string("min_posterior=") + minp});
    e->prepare(d);
    ASSERT_EQ(e->dim(), 2u * k * dim);
    const auto fv = encodeWith(*e, x, dim);
    double norm = 0, worst = 0;
    for (std::size_t i = 0; i < fv.size(); ++i) {
      norm += double(fv[i]) * fv[i];
      worst = std::max(worst, std::abs(double(fv[i]) - ref[i]));
    }
    EXPECT_LT(worst, 1e-6) << "power " << power << ", min_posterior " << minp;
    std::cout << "power " << power << ", min_posterior " << minp << ": largest difference to numpy " << worst << "\n";
    EXPECT_NEAR(norm, 1.0, 1e-5);
    if (std::string(minp) != "0") {
      auto all = makeFisher({std::string("power=") + power});
      all->prepare(d);
      const auto full = encodeWith(*all, x, dim);
      for (std::size_t i = 0; i < fv.size(); ++i) thresholded += std::abs(full[i] - fv[i]) > 1e-4;
    }
  }
  EXPECT_GT(thresholded, 0u) << "min_posterior 0.05 must drop some posteriors of this data";
}

TEST(EncoderFisher, RefusesADictionaryWithoutAGmmAndBadParameters) {
  Dictionary d = gmmDictionary(3, 2, 1);
  d.gmm.reset();
  auto e = makeFisher();
  const std::string msg = errorOf([&] { e->prepare(d); });
  EXPECT_NE(msg.find("has no GMM"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cluster with --gmm"), std::string::npos) << msg;
  EXPECT_NE(errorOf([] { makeFisher({"power=1.5"}); }).find("power must be in (0, 1]"), std::string::npos);
  EXPECT_NE(errorOf([] { makeFisher({"min_posterior=1"}); }).find("min_posterior must be in [0, 1)"), std::string::npos);
  Dictionary bad = gmmDictionary(3, 2, 1);
  bad.gmm->variances[4] = 0.f;
  EXPECT_NE(errorOf([&] { e->prepare(bad); }).find("variance that is not > 0"), std::string::npos);
}
