// Calibration: temperature scaling against a brute-force minimum of the NLL,
// recovery of a known temperature, classes a fold never saw, the out-of-fold
// predictions against crossValidate's (an independent path through the folds),
// determinism across thread counts.
#include "semloc/calibration.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <random>

#include "semloc/error.hpp"
#include "semloc/model.hpp"
#include "semloc/validation.hpp"

using namespace semloc;

namespace {

/// n rows of C logits; truth drawn from softmax(z / t_true).
struct Sample {
  Matrix raw;
  std::vector<std::int32_t> truth;
};

Sample sample(std::size_t n, int C, double t_true, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 2.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Sample s;
  s.raw.rows = n;
  s.raw.cols = static_cast<std::size_t>(C);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> z(static_cast<std::size_t>(C)), p(z.size());
    double sum = 0;
    for (int c = 0; c < C; ++c) {
      z[c] = g(rng);
      s.raw.data.push_back(static_cast<float>(z[c]));
    }
    for (int c = 0; c < C; ++c) sum += p[c] = std::exp(z[c] / t_true);
    double r = u(rng) * sum;
    int t = 0;
    while (t < C - 1 && (r -= p[t]) > 0) ++t;
    s.truth.push_back(t);
  }
  return s;
}

double meanNll(const Sample& s, double T, const std::vector<std::uint8_t>& present) {
  double sum = 0;
  std::size_t rows = 0;
  const std::size_t C = s.raw.cols;
  for (std::size_t i = 0; i < s.raw.rows; ++i) {
    if (!present[i * C + static_cast<std::size_t>(s.truth[i])]) continue;
    const auto p = calibrate(s.raw.row(i), static_cast<int>(C), "decision", T, present.data() + i * C);
    sum -= std::log(static_cast<double>(p[static_cast<std::size_t>(s.truth[i])]));
    ++rows;
  }
  return sum / static_cast<double>(rows);
}

}  // namespace

TEST(Calibration, TemperatureRecoversTheOneTheDataWereDrawnWith) {
  for (double t_true : {0.4, 2.5}) {
    const Sample s = sample(6000, 4, t_true, 7);
    const std::vector<std::uint8_t> all(s.raw.rows * 4, 1);
    const TemperatureFit f = fitTemperature(s.raw, "decision", s.truth, all);
    ASSERT_TRUE(f.fitted);
    EXPECT_EQ(f.rows, s.raw.rows);
    EXPECT_NEAR(f.temperature, t_true, 0.1 * t_true);
    EXPECT_LE(f.nll, f.nll_at_1 + 1e-12);
  }
}

TEST(Calibration, TheFitIsTheMinimumOfABruteForceScan) {
  const Sample s = sample(1500, 5, 1.7, 3);
  std::vector<std::uint8_t> present(s.raw.rows * 5, 1);
  for (std::size_t i = 0; i < s.raw.rows; i += 3) present[i * 5 + 4] = 0;  // class 4 unseen by a third of the folds
  const TemperatureFit f = fitTemperature(s.raw, "decision", s.truth, present);
  double best = 1e300;
  for (int k = 0; k <= 4000; ++k) best = std::min(best, meanNll(s, std::pow(10.0, -3.0 + 6.0 * k / 4000), present));
  EXPECT_LE(f.nll, best + 1e-9) << "T = " << f.temperature;
  EXPECT_NEAR(f.nll, meanNll(s, f.temperature, present), 1e-9) << "nll is the NLL at the fitted T";
  std::size_t eligible = 0;
  for (std::size_t i = 0; i < s.raw.rows; ++i) eligible += present[i * 5 + static_cast<std::size_t>(s.truth[i])];
  EXPECT_EQ(f.rows, eligible) << "rows whose truth their fold never saw are left out";
}

TEST(Calibration, AbsentClassesGetNothingAndProbabilitiesPassAtTemperatureOne) {
  const float raw[3] = {2.0f, 5.0f, 1.0f};
  const std::uint8_t present[3] = {1, 0, 1};
  const auto p = calibrate(raw, 3, "decision", 1.0, present);
  EXPECT_EQ(p[1], 0.0f);
  EXPECT_NEAR(p[0], std::exp(2.0) / (std::exp(2.0) + std::exp(1.0)), 1e-6);
  EXPECT_NEAR(p[0] + p[2], 1.0, 1e-6);
  const float prob[3] = {0.7f, 0.2f, 0.1f};
  const auto q = calibrate(prob, 3, "probability", 1.0, nullptr);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(q[c], prob[c], 1e-6);
  const auto sharp = calibrate(prob, 3, "probability", 0.5, nullptr);  // p^2 renormalized
  EXPECT_NEAR(sharp[0], 0.49 / (0.49 + 0.04 + 0.01), 1e-6);
  EXPECT_THROW(calibrate(prob, 3, "probability", 0.0, nullptr), Error);
  EXPECT_THROW(calibrate(prob, 3, "hmm_filtered", 1.0, nullptr), Error) << "smoothed scores are no classifier's";
  // a plug-in's own kind (docs/plugins.md: negative_sq_distance) is a score, higher = more likely
  const float dist[3] = {-4.0f, -1.0f, -9.0f};
  const auto d = calibrate(dist, 3, "negative_sq_distance", 2.0, nullptr);
  EXPECT_NEAR(d[1], 1.0 / (1.0 + std::exp(-1.5) + std::exp(-4.0)), 1e-6);
}

namespace {

/// A walk of rooms (runs of frames), histograms near each class's prototype.
void walk(Matrix& x, std::vector<std::int32_t>& y, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const std::vector<std::pair<int, int>> visits = {{0, 9}, {1, 6}, {2, 8}, {0, 5}, {3, 7}, {1, 6}, {2, 5}, {0, 8}, {3, 6}};
  x.cols = 8;
  for (auto [c, n] : visits)
    for (int i = 0; i < n; ++i) {
      float sum = 0;
      std::vector<float> row(8);
      for (int d = 0; d < 8; ++d) sum += row[d] = (d / 2 == c ? 1.2f : 0.0f) + u(rng);
      for (float v : row) x.data.push_back(v / sum);
      ++x.rows;
      y.push_back(c);
    }
}

}  // namespace

TEST(Calibration, OutOfFoldPredictionsAreCrossValidateOnBlocks) {
  Matrix x;
  std::vector<std::int32_t> y;
  walk(x, y, 11);
  for (const std::string cls : {"knn", "svm"}) {
    const Params params = resolveClassifierParams(cls, cls == "svm" ? std::vector<std::string>{"cv_folds=0"}
                                                                    : std::vector<std::string>{"k=3"},
                                                  std::nullopt);
    const OutOfFold o = outOfFold(x, y, 4, cls, params, 5);
    EXPECT_EQ(o.fold, blockFolds(x.rows, 5));
    const ValidationResult v = crossValidate(x, y, 4, cls, params, 5, "blocks", 1);
    const Metrics m = computeMetrics(y, o.raw.label, 4);
    EXPECT_EQ(m.confusion, v.pooled.confusion) << cls << ": the same folds, the same fits, the same labels";
    EXPECT_EQ(o.raw.score_kind, cls == "svm" ? "decision" : "neighbour_fraction");
    for (std::size_t i = 0; i < x.rows; ++i) {
      bool seen = false;  // present = the classes of the other blocks
      for (std::size_t j = 0; j < x.rows; ++j) seen = seen || (o.fold[j] != o.fold[i] && y[j] == y[i]);
      EXPECT_EQ(o.present[i * 4 + static_cast<std::size_t>(y[i])], seen ? 1 : 0) << i;
    }
  }
}

TEST(Calibration, FitCalibrationIsTheSameOnOneAndTwoThreads) {
  Matrix x;
  std::vector<std::int32_t> y;
  walk(x, y, 5);
  const Params params = resolveClassifierParams("svm", {}, std::nullopt);
  auto fit = [&](int threads) {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    return fitCalibration(x, y, 4, "svm", params, 5);
  };
  const Calibration a = fit(1), b = fit(2);
  ASSERT_EQ(a.folds, 5);
  EXPECT_TRUE(a.fit.fitted);
  EXPECT_EQ(std::memcmp(&a.fit.temperature, &b.fit.temperature, sizeof(double)), 0);
  EXPECT_EQ(a.cv.label, b.cv.label);
  EXPECT_EQ(a.cv.scores.data, b.cv.scores.data);
  EXPECT_EQ(a.cv.score_kind, kCalibratedKind);
  for (std::size_t i = 0; i < x.rows; ++i) {
    double sum = 0;
    for (std::size_t c = 0; c < 4; ++c) sum += a.cv.scores.row(i)[c];
    EXPECT_NEAR(sum, 1.0, 1e-5);
  }
  // too few frames for folds: none, T = 1
  Matrix one;
  one.rows = 1;
  one.cols = x.cols;
  one.data.assign(x.row(0), x.row(0) + x.cols);
  const Calibration none = fitCalibration(one, {0}, 4, "knn", resolveClassifierParams("knn", {}, std::nullopt), 5);
  EXPECT_EQ(none.folds, 0);
  EXPECT_EQ(none.fit.temperature, 1.0);
}
