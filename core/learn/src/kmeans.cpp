#include "semloc/kmeans.hpp"

#include "semloc/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "semloc/error.hpp"

namespace semloc {

namespace {

// Squared L2 distance in 8 independent lanes, summed in a fixed order: the
// compiler vectorizes it without -ffast-math, and the result does not depend
// on anything but the two vectors.
inline float sqdist(const float* a, const float* b, std::size_t dim) {
  float acc[8] = {0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f};
  std::size_t j = 0;
  for (; j + 8 <= dim; j += 8)
    for (std::size_t l = 0; l < 8; ++l) {
      const float d = a[j + l] - b[j + l];
      acc[l] += d * d;
    }
  float tail = 0.f;
  for (; j < dim; ++j) {
    const float d = a[j] - b[j];
    tail += d * d;
  }
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7])) + tail;
}

constexpr std::size_t kBlock = 2048;  // fixed reduction blocks: results independent of threads

// Uniform double in [0,1) from a 64-bit engine, identical on every platform
// (std::uniform_real_distribution is not specified bit-exactly).
double uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

}  // namespace

SelectionSampler::SelectionSampler(std::uint64_t total, std::uint64_t want, std::uint64_t seed)
    : total_(total), want_(std::min(want, total)), state_(seed ^ 0x9E3779B97F4A7C15ull) {}

bool SelectionSampler::take() {
  if (seen_ >= total_) return false;
  // splitmix64: a counter-based stream, identical on every platform
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  const double u = double(z >> 11) * 0x1.0p-53;
  const bool yes = double(total_ - seen_) * u < double(want_ - taken_);
  ++seen_;
  taken_ += yes;
  return yes;
}

std::uint32_t nearestCentroid(const float* x, const float* c, std::size_t k, std::size_t dim, float* dist2) {
  std::uint32_t best = 0;
  float bd = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < k; ++i) {
    float d = sqdist(x, c + i * dim, dim);
    if (d < bd) {
      bd = d;
      best = static_cast<std::uint32_t>(i);
    }
  }
  if (dist2) *dist2 = bd;
  return best;
}

KMeansResult kmeans(const float* all, std::size_t n_all, std::size_t dim, const KMeansOptions& o) {
  if (o.k == 0) throw Error("k-means: k must be positive");
  if (n_all < o.k)
    throw Error("k-means: " + std::to_string(n_all) + " descriptors cannot make " + std::to_string(o.k) +
                " clusters");
  std::mt19937_64 rng(o.seed);

  // seeded subsample, kept in input order (no copy when every row is used)
  std::size_t n = n_all;
  std::vector<float> picked;
  const float* data = all;
  if (o.max_samples > 0 && n_all > o.max_samples) {
    n = o.max_samples;
    picked.reserve(n * dim);
    SelectionSampler sampler(n_all, n, o.seed);
    for (std::size_t i = 0; i < n_all; ++i)
      if (sampler.take()) picked.insert(picked.end(), all + i * dim, all + (i + 1) * dim);
    data = picked.data();
  }
  auto row = [&](std::size_t i) { return data + i * dim; };

  const std::size_t k = o.k;
  KMeansResult r;
  r.samples = n;
  r.centroids.assign(k * dim, 0.f);

  // ---- k-means++ seeding
  std::vector<float> d2(n);
  std::size_t first = static_cast<std::size_t>(rng() % n);
  std::copy_n(row(first), dim, r.centroids.data());
  parallelFor(n, [&](std::size_t i) { d2[i] = sqdist(row(i), r.centroids.data(), dim); });
  for (std::size_t c = 1; c < k; ++c) {
    double total = 0;
    for (float v : d2) total += v;
    std::size_t chosen = 0;
    if (total > 0) {
      double target = uniform01(rng) * total, acc = 0;
      chosen = n - 1;
      for (std::size_t i = 0; i < n; ++i) {
        acc += d2[i];
        if (acc > target) {
          chosen = i;
          break;
        }
      }
    } else {
      chosen = static_cast<std::size_t>(rng() % n);  // all points coincide with centroids
    }
    float* cc = r.centroids.data() + c * dim;
    std::copy_n(row(chosen), dim, cc);
    parallelFor(n, [&](std::size_t i) { d2[i] = std::min(d2[i], sqdist(row(i), cc, dim)); });
  }

  // ---- Lloyd
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<double> bsum(blocks * k * dim), binert(blocks);
  std::vector<std::uint64_t> bcount(blocks * k);
  // Each pass assigns every point to its nearest centroid (which also gives the
  // statistics of the current centroids), then stops or moves the centroids:
  // at most max_iterations moves, so the result's statistics always describe
  // the centroids returned.
  const std::uint32_t max_moves = std::max<std::uint32_t>(1, o.max_iterations);
  double prev = std::numeric_limits<double>::infinity();
  for (std::uint32_t it = 0;; ++it) {
    parallelFor(blocks, [&](std::size_t b) {
      double* s = bsum.data() + b * k * dim;
      std::uint64_t* cnt = bcount.data() + b * k;
      std::fill(s, s + k * dim, 0.0);
      std::fill(cnt, cnt + k, 0);
      double in = 0;
      for (std::size_t i = b * kBlock; i < std::min(n, (b + 1) * kBlock); ++i) {
        float dd;
        auto l = nearestCentroid(row(i), r.centroids.data(), k, dim, &dd);
        d2[i] = dd;
        in += dd;
        ++cnt[l];
        const float* x = row(i);
        double* sl = s + l * dim;
        for (std::size_t j = 0; j < dim; ++j) sl[j] += x[j];
      }
      binert[b] = in;
    });
    double inertia = 0;
    std::vector<double> sum(k * dim, 0.0);
    std::vector<std::uint64_t> count(k, 0);
    for (std::size_t b = 0; b < blocks; ++b) {
      inertia += binert[b];
      for (std::size_t q = 0; q < k * dim; ++q) sum[q] += bsum[b * k * dim + q];
      for (std::size_t c = 0; c < k; ++c) count[c] += bcount[b * k + c];
    }
    r.iterations = std::min(it + 1, max_moves);
    r.inertia = inertia;
    r.cluster_size = count;
    bool converged = prev < std::numeric_limits<double>::infinity() && prev - inertia <= o.tolerance * prev;
    prev = inertia;
    if (converged || it == max_moves) break;
    // update; an empty cluster takes the point farthest from its centroid
    std::vector<char> taken(n, 0);
    for (std::size_t c = 0; c < k; ++c) {
      float* cc = r.centroids.data() + c * dim;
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
    }
  }
  return r;
}

}  // namespace semloc
