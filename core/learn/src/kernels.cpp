#include "semloc/kernels.hpp"

#include <algorithm>
#include <string>

#include "semloc/error.hpp"
#include "semloc/parallel.hpp"

namespace semloc {

Distance parseDistance(const std::string& name, const std::string& owner) {
  if (name == "chi2") return Distance::Chi2;
  if (name == "l2") return Distance::L2;
  throw Error(owner + ": distance '" + name + "' is not one of chi2, l2");
}

HistogramKernel parseHistogramKernel(const std::string& name, const std::string& owner) {
  if (name == "chi2") return HistogramKernel::Chi2;
  if (name == "intersection") return HistogramKernel::Intersection;
  throw Error(owner + ": kernel '" + name + "' is not one of chi2, intersection");
}

const char* histogramKernelName(HistogramKernel k) {
  return k == HistogramKernel::Chi2 ? "chi2" : "intersection";
}

namespace {
constexpr std::size_t kLanes = 8;

inline double sumLanes(const double* acc) {
  double s = 0.0;
  for (std::size_t l = 0; l < kLanes; ++l) s += acc[l];
  return s;
}

// One chi-square term. Both selects are branch-free, so the blocked loop below
// vectorizes; when s == 0 the term is 0 whatever x and y are.
inline double chi2Term(float xf, float yf) {
  const double x = xf, y = yf;
  const double s = x + y, d = x - y;
  const bool zero = (s == 0.0);
  const double num = zero ? 0.0 : d * d;
  const double den = zero ? 1.0 : s;
  return num / den;
}
}  // namespace

double chi2Distance(const float* x, const float* y, std::size_t dim) {
  double acc[kLanes] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::size_t i = 0;
  for (; i + kLanes <= dim; i += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) acc[l] += chi2Term(x[i + l], y[i + l]);
  for (std::size_t l = 0; i < dim; ++i, ++l) acc[l] += chi2Term(x[i], y[i]);
  return sumLanes(acc);
}

double intersectionKernel(const float* x, const float* y, std::size_t dim) {
  double acc[kLanes] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::size_t i = 0;
  for (; i + kLanes <= dim; i += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) acc[l] += static_cast<double>(std::min(x[i + l], y[i + l]));
  for (std::size_t l = 0; i < dim; ++i, ++l) acc[l] += static_cast<double>(std::min(x[i], y[i]));
  return sumLanes(acc);
}

double l2SquaredDistance(const float* x, const float* y, std::size_t dim) {
  double acc[kLanes] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::size_t i = 0;
  for (; i + kLanes <= dim; i += kLanes)
    for (std::size_t l = 0; l < kLanes; ++l) {
      const double d = static_cast<double>(x[i + l]) - static_cast<double>(y[i + l]);
      acc[l] += d * d;
    }
  for (std::size_t l = 0; i < dim; ++i, ++l) {
    const double d = static_cast<double>(x[i]) - static_cast<double>(y[i]);
    acc[l] += d * d;
  }
  return sumLanes(acc);
}

double distance(Distance d, const float* x, const float* y, std::size_t dim) {
  return d == Distance::Chi2 ? chi2Distance(x, y, dim) : l2SquaredDistance(x, y, dim);
}

std::vector<double> crossDistances(const Matrix& a, const Matrix& b, Distance d) {
  if (a.cols != b.cols)
    throw Error("distances: rows of dimension " + std::to_string(a.cols) + " against rows of dimension " +
                std::to_string(b.cols));
  std::vector<double> out(a.rows * b.rows);
  parallelFor(a.rows, [&](std::size_t i) {
    double* o = out.data() + i * b.rows;
    const float* xi = a.row(i);
    for (std::size_t j = 0; j < b.rows; ++j) o[j] = distance(d, xi, b.row(j), a.cols);
  });
  return out;
}

std::vector<double> selfDistances(const Matrix& x, Distance d) {
  const std::size_t n = x.rows;
  std::vector<double> out(n * n, 0.0);
  parallelFor(n, [&](std::size_t i) {
    const float* xi = x.row(i);
    for (std::size_t j = i + 1; j < n; ++j) out[i * n + j] = distance(d, xi, x.row(j), x.cols);
  });
  // mirror (both orders give identical values; we copy for speed)
  parallelFor(n, [&](std::size_t i) {
    for (std::size_t j = 0; j < i; ++j) out[i * n + j] = out[j * n + i];
  });
  return out;
}

std::vector<double> selfIntersections(const Matrix& x) {
  const std::size_t n = x.rows;
  std::vector<double> out(n * n, 0.0);
  parallelFor(n, [&](std::size_t i) {
    const float* xi = x.row(i);
    for (std::size_t j = i; j < n; ++j) out[i * n + j] = intersectionKernel(xi, x.row(j), x.cols);
  });
  parallelFor(n, [&](std::size_t i) {
    for (std::size_t j = 0; j < i; ++j) out[i * n + j] = out[j * n + i];
  });
  return out;
}

double meanPairDistance(const std::vector<double>& self, std::size_t n) {
  if (n < 2) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) sum += self[i * n + j];
  return sum / (static_cast<double>(n) * static_cast<double>(n - 1) / 2.0);
}

}  // namespace semloc
