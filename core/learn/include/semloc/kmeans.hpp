#pragma once
// k-means for the dictionary of 3D words: greedy k-means++ seeding, Lloyd
// iterations (the scheme of scikit-learn's KMeans). Deterministic for a seed
// whatever the thread count: assignments are exact and independent per point
// (see assignNearest), and sums are reduced in fixed blocks, in order.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace semloc {

struct KMeansOptions {
  std::uint32_t k = 50;
  std::uint64_t seed = 1;
  std::uint32_t max_iterations = 100;
  // Lloyd stops when no assignment changes, or when the squared centroid shift
  // summed over the centroids is at most tolerance x (the mean over the
  // dimensions of the per-dimension variance of the clustered data).
  double tolerance = 1e-4;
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
/// Lloyd skips the points whose label provably stands (Hamerly-style bounds
/// with the rounding of sqdist accounted for), so every pass gives the exact
/// scan's labels and the result is that of the plain algorithm, bit for bit.
/// Throws semloc::Error if n < k.
KMeansResult kmeans(const float* data, std::size_t n, std::size_t dim, const KMeansOptions& o);

/// Index of the nearest centroid (squared L2) of one vector; ties go to the lower index.
std::uint32_t nearestCentroid(const float* x, const float* centroids, std::size_t k, std::size_t dim,
                              float* dist2 = nullptr);

/// nearestCentroid for each of n rows (row-major, dim floats) at once, with the
/// same results bit for bit: labels[i] (and dist2[i], the exact squared distance
/// of the chosen centroid, when dist2 is not null). The distances are estimated
/// by matrix products, blocks of rows against all centroids, and every centroid
/// the rounding bound of the estimate cannot rule out is checked with the
/// exact distance; blocks are fixed by n, so the result is independent of the
/// thread count. Rows or centroids that are not finite (or beyond ~1e15 in
/// norm) fall back to the exact per-row scan.
void assignNearest(const float* x, std::size_t n, const float* centroids, std::size_t k, std::size_t dim,
                   std::uint32_t* labels, float* dist2 = nullptr);

}  // namespace semloc
