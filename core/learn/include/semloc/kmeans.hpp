#pragma once
// k-means for the dictionary of 3D words: k-means++ seeding, Lloyd iterations.
// Deterministic for a seed whatever the thread count: assignments are
// independent per point and centroid sums are reduced in fixed blocks, in order.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace semloc {

struct KMeansOptions {
  std::uint32_t k = 50;
  std::uint64_t seed = 1;
  std::uint32_t max_iterations = 100;
  double tolerance = 1e-4;          // stop when inertia improves by less than this fraction
  std::uint64_t max_samples = 100000; // seeded subsample of the input when larger (0 = use all)
};

struct KMeansResult {
  std::vector<float> centroids;          // k * dim
  std::vector<std::uint64_t> cluster_size; // over the clustered samples
  std::uint32_t iterations = 0;
  double inertia = 0.0;                  // sum of squared distances to the nearest centroid
  std::uint64_t samples = 0;             // points actually clustered
};

/// Knuth's selection sampling (TAOCP vol. 2, Algorithm S): asked once per
/// index 0, 1, ..., total-1 in order, take() says yes for exactly `want` of
/// them, each subset equally likely. O(1) memory, so a sample can be drawn
/// while a file is streamed; deterministic for a seed.
class SelectionSampler {
 public:
  SelectionSampler(std::uint64_t total, std::uint64_t want, std::uint64_t seed);
  bool take();

 private:
  std::uint64_t total_, want_, seen_ = 0, taken_ = 0;
  std::uint64_t state_;
};

/// data: n rows of dim floats. When o.max_samples > 0 and n is larger, a
/// SelectionSampler(n, max_samples, seed) picks the rows clustered.
/// Throws semloc::Error if n < k.
KMeansResult kmeans(const float* data, std::size_t n, std::size_t dim, const KMeansOptions& o);

/// Index of the nearest centroid (squared L2) of one vector; ties go to the lower index.
std::uint32_t nearestCentroid(const float* x, const float* centroids, std::size_t k, std::size_t dim,
                              float* dist2 = nullptr);

}  // namespace semloc
