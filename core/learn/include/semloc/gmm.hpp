#pragma once
// A diagonal-covariance Gaussian mixture fitted by EM, started from a k-means
// result: the generative model behind the Fisher vector encoder (cluster
// --gmm). The scheme is scikit-learn's GaussianMixture(covariance_type='diag')
// with one difference: variances are floored (max), not regularized by an
// added constant, so every step is a constrained EM step and the
// log-likelihood never decreases.
//
// Deterministic for its input whatever the thread count: the points are cut
// into chunks and blocks fixed by n, K and D alone, every product is one
// serial matrix product per fixed block, and every sum is reduced in a fixed
// order. Everything is computed in double, on the data centred on its mean.
// Cost per iteration: O(n K D) (two matrix products of n x 2D by 2D x K);
// memory: O(K D) plus a chunk of about 64 MiB, whatever n.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace semloc {

struct GmmOptions {
  /// EM iterations (M-steps) at most; 0 returns the k-means initialization.
  std::uint32_t max_iterations = 30;
  /// EM stops when the mean log-likelihood per sample changed by less than
  /// this between two E-steps (scikit-learn's tol; the change does not depend
  /// on the scale of the data).
  double tolerance = 1e-3;
  /// Every variance is at least variance_floor x v, v the mean over the
  /// dimensions of the per-dimension variance of the data (the scale k-means'
  /// tolerance uses). Must be > 0.
  double variance_floor = 1e-3;
};

struct GmmResult {
  std::size_t k = 0, dim = 0;
  std::vector<double> weights;    // k, summing to 1
  std::vector<double> means;      // k * dim, row-major
  std::vector<double> variances;  // k * dim, every one >= floor
  std::uint32_t iterations = 0;   // M-steps done
  bool converged = false;         // stopped by the tolerance (not by max_iterations)
  /// Mean log-likelihood per sample of the returned parameters.
  double log_likelihood = 0.0;
  /// Mean log-likelihood per sample of the initialization and after each
  /// M-step: iterations + 1 values, the last one log_likelihood.
  std::vector<double> trace;
  double floor = 0.0;             // the absolute variance floor used
  std::uint64_t samples = 0;
};

/// The initialization from k-means (centroids: k rows of dim floats, from the
/// same data): means = centroids, variances = the squared deviations of each
/// cluster's points (nearest centroid, assignNearest) from its centroid,
/// averaged, then floored; weights = cluster sizes / n (plus 10 machine
/// epsilons each, as scikit-learn's M-step, so an empty cluster keeps a
/// finite log-weight). Then EM as above on data (n rows of dim floats).
/// Throws semloc::Error when n < k, k == 0, the floor is not > 0, the data
/// are not finite or have no spread.
GmmResult fitGmm(const float* data, std::size_t n, std::size_t dim, const float* centroids, std::size_t k,
                 const GmmOptions& o);

}  // namespace semloc
