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

/// data: n rows of dim floats. Throws semloc::Error if n < k.
KMeansResult kmeans(const float* data, std::size_t n, std::size_t dim, const KMeansOptions& o);

/// Index of the nearest centroid (squared L2) of one vector; ties go to the lower index.
std::uint32_t nearestCentroid(const float* x, const float* centroids, std::size_t k, std::size_t dim,
                              float* dist2 = nullptr);

}  // namespace semloc
