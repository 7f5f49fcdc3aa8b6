#include "semloc/kernels.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "semloc/error.hpp"

using namespace semloc;

TEST(Kernels, Chi2ByHand) {
  // terms: (1-3)^2/4 = 1, (2-0)^2/2 = 2, 0/0 -> 0, (0.5-0.25)^2/0.75 = 1/12
  const float x[] = {1.0f, 2.0f, 0.0f, 0.5f};
  const float y[] = {3.0f, 0.0f, 0.0f, 0.25f};
  EXPECT_DOUBLE_EQ(chi2Distance(x, y, 4), 1.0 + 2.0 + 0.0 + 1.0 / 12.0);
  EXPECT_DOUBLE_EQ(chi2Distance(y, x, 4), chi2Distance(x, y, 4));
  EXPECT_DOUBLE_EQ(chi2Distance(x, x, 4), 0.0);
  // all-zero rows: every term is 0/0 -> 0 (no NaN)
  const float z[4] = {0, 0, 0, 0};
  EXPECT_EQ(chi2Distance(z, z, 4), 0.0);
  // zero against non-zero: sum of the other row
  EXPECT_DOUBLE_EQ(chi2Distance(x, z, 4), 1.0 + 2.0 + 0.5);
  // a sum of exactly zero with non-zero entries still counts zero
  const float a[] = {1.0f, -1.0f}, b[] = {-1.0f, 1.0f};
  EXPECT_EQ(chi2Distance(a, b, 2), 0.0);
  EXPECT_DOUBLE_EQ(l2SquaredDistance(x, y, 4), 4.0 + 4.0 + 0.0 + 0.0625);
  EXPECT_DOUBLE_EQ(expChi2FromDistance(chi2Distance(x, y, 4), 0.5), std::exp(-0.5 * (3.0 + 1.0 / 12.0)));
}

TEST(Kernels, BlockedSumMatchesPlainLoopForAllTailLengths) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (std::size_t dim = 1; dim <= 37; ++dim) {
    std::vector<float> x(dim), y(dim);
    for (std::size_t i = 0; i < dim; ++i) {
      x[i] = i % 5 == 0 ? 0.0f : u(rng);
      y[i] = i % 7 == 0 ? 0.0f : u(rng);
      if (i % 5 == 0 && i % 7 == 0) y[i] = 0.0f;  // both zero
    }
    double ref = 0.0, ref2 = 0.0;
    for (std::size_t i = 0; i < dim; ++i) {
      const double s = double(x[i]) + y[i], d = double(x[i]) - y[i];
      if (s != 0) ref += d * d / s;
      ref2 += d * d;
    }
    EXPECT_NEAR(chi2Distance(x.data(), y.data(), dim), ref, 1e-12 * (1 + ref)) << dim;
    EXPECT_NEAR(l2SquaredDistance(x.data(), y.data(), dim), ref2, 1e-12 * (1 + ref2)) << dim;
  }
}

static Matrix randomMatrix(std::size_t rows, std::size_t cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Matrix m;
  m.rows = rows;
  m.cols = cols;
  for (std::size_t i = 0; i < rows * cols; ++i) m.data.push_back(u(rng) < 0.2f ? 0.0f : u(rng));
  return m;
}

TEST(Kernels, MatricesAgreeWithPairwiseAndIgnoreThreads) {
  const Matrix a = randomMatrix(23, 19, 1), b = randomMatrix(11, 19, 2);
  std::vector<double> self1, cross1, self2, cross2;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    self1 = selfDistances(a, Distance::Chi2);
    cross1 = crossDistances(a, b, Distance::L2);
  }
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
    self2 = selfDistances(a, Distance::Chi2);
    cross2 = crossDistances(a, b, Distance::L2);
  }
  EXPECT_EQ(self1, self2);
  EXPECT_EQ(cross1, cross2);
  double sum = 0.0;
  for (std::size_t i = 0; i < a.rows; ++i) {
    EXPECT_EQ(self1[i * a.rows + i], 0.0);
    for (std::size_t j = 0; j < a.rows; ++j) {
      EXPECT_EQ(self1[i * a.rows + j], chi2Distance(a.row(i), a.row(j), a.cols));
      if (j > i) sum += self1[i * a.rows + j];
    }
    for (std::size_t j = 0; j < b.rows; ++j)
      EXPECT_EQ(cross1[i * b.rows + j], l2SquaredDistance(a.row(i), b.row(j), a.cols));
  }
  EXPECT_DOUBLE_EQ(meanPairDistance(self1, a.rows), sum / (23.0 * 22.0 / 2.0));
  EXPECT_EQ(meanPairDistance(self1, 1), 0.0);
  EXPECT_THROW(crossDistances(a, randomMatrix(2, 5, 3), Distance::Chi2), Error);
  EXPECT_EQ(parseDistance("chi2", "t"), Distance::Chi2);
  EXPECT_EQ(parseDistance("l2", "t"), Distance::L2);
  EXPECT_THROW(parseDistance("cosine", "t"), Error);
}

TEST(Kernels, IntersectionByHandAndBruteForce) {
  // min terms: 1, 0, 0, 0.25
  const float x[] = {1.0f, 2.0f, 0.0f, 0.5f};
  const float y[] = {3.0f, 0.0f, 0.0f, 0.25f};
  EXPECT_DOUBLE_EQ(intersectionKernel(x, y, 4), 1.25);
  EXPECT_EQ(intersectionKernel(y, x, 4), intersectionKernel(x, y, 4));
  EXPECT_DOUBLE_EQ(intersectionKernel(x, x, 4), 3.5);  // K(x, x) = sum x_i
  const float z[4] = {0, 0, 0, 0};
  EXPECT_EQ(intersectionKernel(x, z, 4), 0.0);
  // every tail length of the 8-lane sum against a plain loop
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (std::size_t dim = 1; dim <= 37; ++dim) {
    std::vector<float> a(dim), b(dim);
    double ref = 0.0;
    for (std::size_t i = 0; i < dim; ++i) {
      a[i] = i % 3 == 0 ? 0.0f : u(rng);
      b[i] = u(rng);
      ref += std::min(double(a[i]), double(b[i]));
    }
    EXPECT_NEAR(intersectionKernel(a.data(), b.data(), dim), ref, 1e-12 * (1 + ref)) << dim;
  }
}

TEST(Kernels, IntersectionMatrixAgreesWithPairwiseAndIgnoresThreads) {
  const Matrix a = randomMatrix(29, 21, 4);
  std::vector<double> k1, k2;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    k1 = selfIntersections(a);
  }
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
    k2 = selfIntersections(a);
  }
  EXPECT_EQ(k1, k2);
  for (std::size_t i = 0; i < a.rows; ++i)
    for (std::size_t j = 0; j < a.rows; ++j) {
      double ref = 0.0;
      for (std::size_t d = 0; d < a.cols; ++d) ref += std::min(double(a.row(i)[d]), double(a.row(j)[d]));
      EXPECT_NEAR(k1[i * a.rows + j], ref, 1e-12 * (1 + ref)) << i << "," << j;
      EXPECT_EQ(k1[i * a.rows + j], intersectionKernel(a.row(i), a.row(j), a.cols));
    }
  EXPECT_EQ(parseHistogramKernel("chi2", "t"), HistogramKernel::Chi2);
  EXPECT_EQ(parseHistogramKernel("intersection", "t"), HistogramKernel::Intersection);
  try {
    parseHistogramKernel("rbf", "classifier svm");
    ADD_FAILURE() << "no error for kernel rbf";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "classifier svm: kernel 'rbf' is not one of chi2, intersection");
  }
  EXPECT_STREQ(histogramKernelName(HistogramKernel::Intersection), "intersection");
}
