#include "semloc/kmeans.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <random>

#include "semloc/error.hpp"

using namespace semloc;

namespace {
// n points around each of `centres` (dim 3), well separated
std::vector<float> blobs(const std::vector<std::array<float, 3>>& centres, std::size_t per, float sigma,
                         std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> nd(0.f, sigma);
  std::vector<float> out;
  for (std::size_t i = 0; i < per; ++i)
    for (const auto& c : centres)
      for (int j = 0; j < 3; ++j) out.push_back(c[j] + nd(rng));
  return out;
}
}  // namespace

TEST(KMeans, RecoversWellSeparatedClusters) {
  std::vector<std::array<float, 3>> centres = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 10}, {10, 10, 10}};
  auto data = blobs(centres, 200, 0.3f, 3);
  KMeansOptions o;
  o.k = 5;
  auto r = kmeans(data.data(), data.size() / 3, 3, o);
  ASSERT_EQ(r.centroids.size(), 15u);
  for (const auto& c : centres) {
    float best = 1e9f;
    for (int i = 0; i < 5; ++i) {
      float d = 0;
      for (int j = 0; j < 3; ++j) d += (r.centroids[i * 3 + j] - c[j]) * (r.centroids[i * 3 + j] - c[j]);
      best = std::min(best, d);
    }
    EXPECT_LT(best, 0.05f) << "no centroid near (" << c[0] << "," << c[1] << "," << c[2] << ")";
  }
  for (auto s : r.cluster_size) EXPECT_EQ(s, 200u);
  EXPECT_LT(r.inertia, 1000 * 3 * 0.3 * 0.3 * 1.5);
}

TEST(KMeans, DeterministicAcrossThreadCountsAndSeedMatters) {
  auto data = blobs({{0, 0, 0}, {1, 1, 1}, {2, 0, 1}}, 3000, 0.8f, 5);  // overlapping: many iterations
  KMeansOptions o;
  o.k = 8;
  o.seed = 11;
  KMeansResult a, b, c;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    a = kmeans(data.data(), data.size() / 3, 3, o);
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    b = kmeans(data.data(), data.size() / 3, 3, o);
  }
  EXPECT_EQ(a.centroids, b.centroids);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.inertia, b.inertia);
  o.seed = 12;
  c = kmeans(data.data(), data.size() / 3, 3, o);
  EXPECT_NE(a.centroids, c.centroids);
}

TEST(KMeans, SubsamplesAndRejectsTooFewPoints) {
  auto data = blobs({{0, 0, 0}, {5, 5, 5}}, 500, 0.1f, 1);
  KMeansOptions o;
  o.k = 2;
  o.max_samples = 100;
  auto r = kmeans(data.data(), 1000, 3, o);
  EXPECT_EQ(r.samples, 100u);
  EXPECT_EQ(r.cluster_size[0] + r.cluster_size[1], 100u);
  o.k = 2000;
  EXPECT_THROW(kmeans(data.data(), 1000, 3, o), Error);
}

TEST(KMeans, DuplicatePointsStillGiveKCentroids) {
  std::vector<float> data(3 * 50, 1.0f);  // one point repeated
  for (int i = 0; i < 3; ++i) data[i] = 2.0f;
  KMeansOptions o;
  o.k = 3;
  auto r = kmeans(data.data(), 50, 3, o);
  EXPECT_EQ(r.centroids.size(), 9u);
  EXPECT_EQ(r.cluster_size[0] + r.cluster_size[1] + r.cluster_size[2], 50u);
}
