#pragma once
// Distances and kernels between histogram rows, shared by the svm and knn
// classifiers.
//
//   chi2(x, y)        = sum_i (x_i - y_i)^2 / (x_i + y_i), terms with x_i + y_i = 0 count 0
//   l2sq(x, y)        = sum_i (x_i - y_i)^2               (squared Euclidean)
//   K_gamma(x, y)     = exp(-gamma * chi2(x, y))           (exponential chi-square kernel)
//   min(x, y)         = sum_i min(x_i, y_i)                 (histogram intersection kernel: Swain &
//                       Ballard 1991; positive definite on histograms >= 0, Maji, Berg & Malik CVPR 2008)
//
// Inputs are float32; every term and the sum are computed in double, in a
// fixed order (8 independent lanes, then the lanes summed 0..7), so a value
// does not depend on the thread count or on which other rows are computed.
// chi2 and min are exactly symmetric: chi2(x, y) == chi2(y, x) bit for bit.
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "semloc/matrix.hpp"

namespace semloc {

enum class Distance { Chi2, L2 };

/// "chi2" or "l2"; anything else throws semloc::Error naming `owner`.
Distance parseDistance(const std::string& name, const std::string& owner);

double chi2Distance(const float* x, const float* y, std::size_t dim);
double l2SquaredDistance(const float* x, const float* y, std::size_t dim);
double distance(Distance d, const float* x, const float* y, std::size_t dim);

/// D[i * b.rows + j] = distance(a_i, b_j), rows of `a` in parallel (TBB).
/// a.cols must equal b.cols.
std::vector<double> crossDistances(const Matrix& a, const Matrix& b, Distance d);

/// Symmetric N x N distance matrix of the rows of x (upper triangle computed,
/// mirrored; zero diagonal), rows in parallel.
std::vector<double> selfDistances(const Matrix& x, Distance d);

/// Mean of the off-diagonal entries of a symmetric N x N distance matrix
/// (mean over the N(N-1)/2 pairs i < j), summed in row order; 0 when N < 2.
double meanPairDistance(const std::vector<double>& self, std::size_t n);

/// The svm classifier's kernels (its parameter `kernel`).
enum class HistogramKernel { Chi2, Intersection };

/// "chi2" or "intersection"; anything else throws semloc::Error
/// "<owner>: kernel '<name>' is not one of chi2, intersection".
HistogramKernel parseHistogramKernel(const std::string& name, const std::string& owner);
const char* histogramKernelName(HistogramKernel k);

/// sum_i min(x_i, y_i), in double, 8 lanes like chi2Distance.
double intersectionKernel(const float* x, const float* y, std::size_t dim);

/// Symmetric N x N matrix of intersectionKernel between the rows of x (upper
/// triangle and diagonal computed, mirrored), rows in parallel.
std::vector<double> selfIntersections(const Matrix& x);

/// exp(-gamma * chi2) from a distance value.
inline double expChi2FromDistance(double chi2, double gamma) { return std::exp(-gamma * chi2); }

}  // namespace semloc
