#include "semloc/kmeans.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <limits>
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

// assignNearest against nearestCentroid on every row: labels and distances bit for bit
void expectSameAsScan(const std::vector<float>& x, const std::vector<float>& c, std::size_t dim,
                      const std::string& what) {
  const std::size_t n = x.size() / dim, k = c.size() / dim;
  std::vector<std::uint32_t> label(n, 12345);
  std::vector<float> d(n, -1.f);
  assignNearest(x.data(), n, c.data(), k, dim, label.data(), d.data());
  std::size_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    float e;
    const auto l = nearestCentroid(x.data() + i * dim, c.data(), k, dim, &e);
    if (l != label[i] || !(e == d[i] || (std::isnan(e) && std::isnan(d[i])))) {
      if (++bad <= 5) ADD_FAILURE() << what << ": row " << i << " scan " << l << " (" << e << ") blocks " << label[i] << " (" << d[i] << ")";
    }
  }
  EXPECT_EQ(bad, 0u) << what;
  std::vector<std::uint32_t> only(n);
  assignNearest(x.data(), n, c.data(), k, dim, only.data());  // without distances
  EXPECT_EQ(only, label) << what;
}

std::vector<float> uniformRows(std::size_t n, std::size_t dim, float lo, float hi, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n * dim);
  for (auto& f : v) f = u(rng);
  return v;
}

// FPFH-like rows: `parts` sub-histograms of `bins` bins each summing to 100,
// most of the mass in a few bins (many exact zeros)
std::vector<float> histogramRows(std::size_t n, std::size_t parts, std::size_t bins, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, bins - 1);
  std::uniform_int_distribution<int> hits(1, 12);
  std::vector<float> v(n * parts * bins, 0.f);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t p = 0; p < parts; ++p) {
      float* h = v.data() + (i * parts + p) * bins;
      const int m = hits(rng);
      for (int q = 0; q < m; ++q) h[pick(rng)] += 100.f / float(m);
    }
  return v;
}
}  // namespace

TEST(AssignNearest, EqualsTheScanOnRandomData) {
  for (std::size_t dim : {1u, 3u, 7u, 8u, 33u, 250u}) {
    for (std::size_t k : {1u, 2u, 17u, 50u}) {
      const std::size_t n = dim > 100 ? 1500 : 3001;  // not a multiple of the block
      auto x = uniformRows(n, dim, -1.f, 1.f, std::uint32_t(dim * 100 + k));
      auto c = uniformRows(k, dim, -0.3f, 0.3f, std::uint32_t(dim * 100 + k + 7));
      expectSameAsScan(x, c, dim, "dim " + std::to_string(dim) + " k " + std::to_string(k));
    }
  }
  // far from the origin: the products cancel badly without centring
  auto x = uniformRows(2000, 33, 1000.f, 1001.f, 5);
  auto c = uniformRows(40, 33, 1000.4f, 1000.6f, 6);
  expectSameAsScan(x, c, 33, "offset");
  // centroids among the points and points on the centroids
  auto y = uniformRows(1000, 12, 0.f, 1.f, 8);
  std::vector<float> cy(y.begin(), y.begin() + 30 * 12);
  expectSameAsScan(y, cy, 12, "centroids are points");
}

TEST(AssignNearest, TiesGoToTheLowerIndexLikeTheScan) {
  const std::size_t dim = 5;
  // duplicate centroids, and points exactly halfway between two centroids
  std::vector<float> c = uniformRows(6, dim, -2.f, 2.f, 3);
  std::vector<float> dup(c.begin() + 2 * dim, c.begin() + 3 * dim);
  c.insert(c.begin() + 4 * dim, dup.begin(), dup.end());  // centroid 4 = centroid 2
  c.insert(c.end(), dup.begin(), dup.end());              // and the last one too
  c.insert(c.begin(), c.begin() + dim, c.begin() + 2 * dim);  // centroid 0 = centroid 1
  auto x = uniformRows(2000, dim, -2.f, 2.f, 4);
  for (std::size_t i = 0; i < 200; ++i) std::copy_n(c.begin() + (i % (c.size() / dim)) * dim, dim, x.begin() + i * dim);
  expectSameAsScan(x, c, dim, "duplicates");
  // integer grid: many exactly equal distances
  std::vector<float> g, gc;
  for (int a = -3; a <= 3; ++a)
    for (int b = -3; b <= 3; ++b)
      for (int e = -3; e <= 3; ++e) g.insert(g.end(), {float(a), float(b), float(e)});
  for (int a = -2; a <= 2; a += 2)
    for (int b = -2; b <= 2; b += 2) gc.insert(gc.end(), {float(a), float(b), 0.f, float(b), float(a), 1.f});
  expectSameAsScan(g, gc, 3, "grid");
  // one centroid repeated k times: everything goes to 0
  std::vector<float> same;
  for (int q = 0; q < 9; ++q) same.insert(same.end(), dup.begin(), dup.end());
  expectSameAsScan(x, same, dim, "all equal");
}

TEST(AssignNearest, EqualsTheScanOnHistograms) {
  auto x = histogramRows(4000, 3, 11, 21);  // 33 bins, like FPFH
  // centroids: k-means of the same kind of data (means of histograms) and raw rows
  KMeansOptions o;
  o.k = 50;
  o.max_iterations = 5;
  auto r = kmeans(x.data(), 4000, 33, o);
  expectSameAsScan(x, r.centroids, 33, "fpfh-like vs k-means centroids");
  std::vector<float> raw(x.begin(), x.begin() + 50 * 33);
  expectSameAsScan(x, raw, 33, "fpfh-like vs rows");
  auto w = histogramRows(1200, 1, 125, 22);  // PFH-like, 125 bins, sparse
  std::vector<float> rw(w.begin() + 100 * 125, w.begin() + 300 * 125);
  expectSameAsScan(w, rw, 125, "pfh-like");
}

TEST(AssignNearest, NonFiniteFallsBackToTheScan) {
  const std::size_t dim = 4;
  auto x = uniformRows(700, dim, -1.f, 1.f, 30);
  auto c = uniformRows(6, dim, -1.f, 1.f, 31);
  x[3 * dim + 1] = std::numeric_limits<float>::quiet_NaN();
  x[10 * dim] = std::numeric_limits<float>::infinity();
  x[11 * dim + 2] = 3e37f;
  expectSameAsScan(x, c, dim, "bad rows");
  c[2 * dim + 3] = std::numeric_limits<float>::quiet_NaN();
  expectSameAsScan(x, c, dim, "bad centroid");
  std::vector<std::uint32_t> none;
  assignNearest(x.data(), 0, c.data(), 6, dim, none.data());  // no rows: nothing to do
}

TEST(KMeans, StatisticsDescribeTheReturnedCentroids) {
  auto x = histogramRows(6000, 3, 11, 40);
  KMeansOptions o;
  o.k = 20;
  o.seed = 3;
  auto r = kmeans(x.data(), 6000, 33, o);
  EXPECT_LT(r.iterations, o.max_iterations);  // converged
  std::vector<std::uint32_t> label(6000);
  std::vector<float> d(6000);
  assignNearest(x.data(), 6000, r.centroids.data(), 20, 33, label.data(), d.data());
  std::vector<std::uint64_t> count(20, 0);
  for (auto l : label) ++count[l];
  EXPECT_EQ(count, r.cluster_size);
  double inertia = 0;
  for (auto v : d) inertia += v;
  EXPECT_NEAR(inertia, r.inertia, 1e-9 * inertia);
  o.max_iterations = 2;
  auto two = kmeans(x.data(), 6000, 33, o);
  EXPECT_EQ(two.iterations, 2u);
  EXPECT_GE(two.inertia, r.inertia);
}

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
  // histograms of 33 bins, several product blocks and reduction blocks
  auto h = histogramRows(5000, 3, 11, 9);
  o.k = 30;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    a = kmeans(h.data(), 5000, 33, o);
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    b = kmeans(h.data(), 5000, 33, o);
  }
  EXPECT_EQ(a.centroids, b.centroids);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.inertia, b.inertia);
  EXPECT_EQ(a.cluster_size, b.cluster_size);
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

namespace {
// The plain algorithm, written from the documented scheme with nothing but
// nearestCentroid: greedy k-means++ (2 + ln k candidates by D², the one of
// least potential), then Lloyd passes that scan every point against every
// centroid, sums per block of 2048 points in point order reduced in block
// order, stopping when no label changes or the squared shift sum is at most
// tol x the mean variance. kmeans() skips most of the work (bounds, kept
// sums) and must still give exactly this.
KMeansResult plainKMeans(const std::vector<float>& x, std::size_t dim, const KMeansOptions& o) {
  const std::size_t n = x.size() / dim, k = o.k, B = 2048, blocks = (n + B - 1) / B;
  auto row = [&](std::size_t i) { return x.data() + i * dim; };
  auto sq = [&](const float* a, const float* c) {
    float d;
    nearestCentroid(a, c, 1, dim, &d);
    return d;
  };
  std::mt19937_64 rng(o.seed);
  auto u01 = [&] { return double(rng() >> 11) * 0x1.0p-53; };
  std::vector<double> mu(dim, 0.0), var(dim, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < dim; ++j) mu[j] += row(i)[j];
  for (auto& m : mu) m /= double(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < dim; ++j) var[j] += (double(row(i)[j]) - mu[j]) * (double(row(i)[j]) - mu[j]);
  double v = 0;
  for (auto s : var) v += s / double(n);
  v /= double(dim);
  const double tol = o.tolerance * v;
  KMeansResult r;
  r.centroids.assign(k * dim, 0.f);
  const std::size_t first = static_cast<std::size_t>(rng() % n);
  std::copy_n(row(first), dim, r.centroids.data());
  std::vector<float> d2(n);
  for (std::size_t i = 0; i < n; ++i) d2[i] = sq(row(i), r.centroids.data());
  const std::size_t trials = 2 + static_cast<std::size_t>(std::floor(std::log(double(k))));
  std::vector<double> cum(n);
  for (std::size_t c = 1; c < k; ++c) {
    double acc = 0;
    for (std::size_t i = 0; i < n; ++i) cum[i] = acc += d2[i];
    std::vector<std::size_t> ids;
    if (acc > 0) {
      for (std::size_t t = 0; t < trials; ++t) {
        std::size_t i = std::upper_bound(cum.begin(), cum.end(), u01() * acc) - cum.begin();
        if (i >= n) {
          i = n - 1;
          while (i > 0 && d2[i] <= 0) --i;
        }
        ids.push_back(i);
      }
    } else {
      ids.push_back(static_cast<std::size_t>(rng() % n));
    }
    std::size_t best = 0;
    double best_pot = std::numeric_limits<double>::infinity();
    std::vector<float> best_d2;
    for (std::size_t t = 0; t < ids.size(); ++t) {
      std::vector<double> bp(blocks, 0.0);
      std::vector<float> nd(n);
      for (std::size_t i = 0; i < n; ++i) {
        nd[i] = std::min(d2[i], sq(row(i), row(ids[t])));
        bp[i / B] += nd[i];
      }
      double p = 0;
      for (double q : bp) p += q;
      if (p < best_pot) {
        best_pot = p;
        best = t;
        best_d2 = nd;
      }
    }
    std::copy_n(row(ids[best]), dim, r.centroids.data() + c * dim);
    d2 = best_d2;
  }
  std::vector<std::uint32_t> label(n), prev;
  double shift = std::numeric_limits<double>::infinity();
  const std::uint32_t max_moves = std::max<std::uint32_t>(1, o.max_iterations);
  for (std::uint32_t it = 0;; ++it) {
    std::vector<double> bs(blocks * k * dim, 0.0), bi(blocks, 0.0);
    std::vector<std::uint64_t> bc(blocks * k, 0);
    for (std::size_t i = 0; i < n; ++i) {
      label[i] = nearestCentroid(row(i), r.centroids.data(), k, dim, &d2[i]);
      const std::size_t b = i / B;
      bi[b] += d2[i];
      ++bc[b * k + label[i]];
      for (std::size_t j = 0; j < dim; ++j) bs[(b * k + label[i]) * dim + j] += row(i)[j];
    }
    std::vector<double> sum(k * dim, 0.0);
    std::vector<std::uint64_t> count(k, 0);
    double inertia = 0;
    for (std::size_t b = 0; b < blocks; ++b) {
      inertia += bi[b];
      for (std::size_t q = 0; q < k * dim; ++q) sum[q] += bs[b * k * dim + q];
      for (std::size_t c = 0; c < k; ++c) count[c] += bc[b * k + c];
    }
    r.iterations = std::min(it + 1, max_moves);
    r.inertia = inertia;
    r.cluster_size = count;
    if ((it > 0 && (label == prev || shift <= tol)) || it == max_moves) break;
    prev = label;
    shift = 0;
    std::vector<char> taken(n, 0);
    for (std::size_t c = 0; c < k; ++c) {
      float* cc = r.centroids.data() + c * dim;
      std::vector<float> old(cc, cc + dim);
      if (count[c] > 0) {
        for (std::size_t j = 0; j < dim; ++j) cc[j] = static_cast<float>(sum[c * dim + j] / double(count[c]));
      } else {
        std::size_t far = 0;
        float fd = -1.f;
        for (std::size_t i = 0; i < n; ++i)
          if (!taken[i] && d2[i] > fd) {
            fd = d2[i];
            far = i;
          }
        taken[far] = 1;
        d2[far] = 0.f;
        std::copy_n(row(far), dim, cc);
      }
      for (std::size_t j = 0; j < dim; ++j) shift += (double(cc[j]) - double(old[j])) * (double(cc[j]) - double(old[j]));
    }
  }
  r.samples = n;
  return r;
}

void expectSameAsPlain(const std::vector<float>& x, std::size_t dim, const KMeansOptions& o, const std::string& what) {
  const auto fast = kmeans(x.data(), x.size() / dim, dim, o);
  const auto plain = plainKMeans(x, dim, o);
  EXPECT_EQ(fast.iterations, plain.iterations) << what;
  EXPECT_EQ(fast.centroids, plain.centroids) << what;
  EXPECT_EQ(fast.cluster_size, plain.cluster_size) << what;
  EXPECT_EQ(fast.inertia, plain.inertia) << what;
}
}  // namespace

TEST(KMeans, BoundsGiveExactlyThePlainAlgorithm) {
  KMeansOptions o;
  o.seed = 4;
  o.k = 12;
  // overlapping blobs: many passes, labels changing late
  expectSameAsPlain(blobs({{0, 0, 0}, {1, 1, 1}, {2, 0, 1}, {0, 2, 2}}, 1500, 0.7f, 8), 3, o, "blobs");
  // FPFH-like (33 bins, the direct seeding) and PFHRGB-like (250 bins, the products)
  o.k = 25;
  expectSameAsPlain(histogramRows(5000, 3, 11, 12), 33, o, "fpfh-like");
  o.k = 20;
  o.max_iterations = 30;
  expectSameAsPlain(histogramRows(2500, 2, 125, 13), 250, o, "pfhrgb-like");
  // duplicates: ties everywhere, empty clusters refilled
  std::vector<float> dup;
  for (int i = 0; i < 3000; ++i) {
    const float v = float(i % 7);
    dup.insert(dup.end(), {v, v * 0.5f, 1.f});
  }
  o.k = 9;
  o.max_iterations = 100;
  expectSameAsPlain(dup, 3, o, "duplicates");
}

TEST(KMeans, SeedingBoundsAtLargeKGiveExactlyThePlainAlgorithm) {
  // many seeds per point: most point x candidate pairs are decided by the
  // triangle inequality (seeding) and most points by the bounds (Lloyd); the
  // products' bound joins in at 250 dimensions
  KMeansOptions o;
  o.seed = 7;
  o.k = 300;
  o.max_iterations = 4;
  expectSameAsPlain(histogramRows(3000, 3, 11, 21), 33, o, "fpfh-like, k 300");
  o.k = 120;
  o.max_iterations = 2;
  expectSameAsPlain(histogramRows(1200, 2, 125, 22), 250, o, "pfhrgb-like, k 120");
}
