// Metrics on hand-made cases, every value worked out by hand.
#include <gtest/gtest.h>

#include "semloc/error.hpp"
#include "semloc/metrics.hpp"

using semloc::computeMetrics;
using semloc::Metrics;

namespace {
constexpr double kEps = 1e-12;
}

TEST(Metrics, PerfectPrediction) {
  const Metrics m = computeMetrics({0, 1, 2, 2}, {0, 1, 2, 2}, 3);
  EXPECT_EQ(m.n_frames, 4u);
  EXPECT_EQ(m.correct, 4);
  EXPECT_DOUBLE_EQ(m.accuracy, 1.0);
  EXPECT_DOUBLE_EQ(*m.balanced_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(*m.macro_f1, 1.0);
  EXPECT_EQ(m.count(2, 2), 2);
  EXPECT_EQ(m.count(0, 1), 0);
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_DOUBLE_EQ(*m.per_class[c].precision, 1.0);
    EXPECT_DOUBLE_EQ(*m.per_class[c].recall, 1.0);
  }
}

// truth  0 0 0 1 1 2
// pred   0 0 1 1 1 0
// confusion rows=truth: [2 1 0] [0 2 0] [1 0 0]
TEST(Metrics, MixedCaseWithNeverPredictedClass) {
  const Metrics m = computeMetrics({0, 0, 0, 1, 1, 2}, {0, 0, 1, 1, 1, 0}, 3);
  const std::int64_t expect[3][3] = {{2, 1, 0}, {0, 2, 0}, {1, 0, 0}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(m.count(r, c), expect[r][c]) << r << "," << c;
  EXPECT_EQ(m.correct, 4);
  EXPECT_NEAR(m.accuracy, 4.0 / 6.0, kEps);

  EXPECT_EQ(m.per_class[0].support, 3);
  EXPECT_EQ(m.per_class[1].support, 2);
  EXPECT_EQ(m.per_class[2].support, 1);
  EXPECT_EQ(m.per_class[0].predicted, 3);
  EXPECT_EQ(m.per_class[1].predicted, 3);
  EXPECT_EQ(m.per_class[2].predicted, 0);

  EXPECT_NEAR(*m.per_class[0].recall, 2.0 / 3.0, kEps);
  EXPECT_NEAR(*m.per_class[1].recall, 1.0, kEps);
  EXPECT_NEAR(*m.per_class[2].recall, 0.0, kEps);
  EXPECT_NEAR(*m.per_class[0].precision, 2.0 / 3.0, kEps);
  EXPECT_NEAR(*m.per_class[1].precision, 2.0 / 3.0, kEps);
  EXPECT_FALSE(m.per_class[2].precision.has_value());  // never predicted
  EXPECT_NEAR(*m.per_class[0].f1, 2.0 / 3.0, kEps);
  EXPECT_NEAR(*m.per_class[1].f1, 0.8, kEps);  // 2PR/(P+R) with P=2/3, R=1
  EXPECT_NEAR(*m.per_class[2].f1, 0.0, kEps);  // in the truth, never found

  EXPECT_NEAR(*m.balanced_accuracy, (2.0 / 3.0 + 1.0 + 0.0) / 3.0, kEps);
  EXPECT_NEAR(*m.macro_precision, 2.0 / 3.0, kEps);  // class 2 left out
  EXPECT_NEAR(*m.macro_f1, (2.0 / 3.0 + 0.8 + 0.0) / 3.0, kEps);

  EXPECT_NEAR(*m.normalized(0, 0), 2.0 / 3.0, kEps);
  EXPECT_NEAR(*m.normalized(0, 1), 1.0 / 3.0, kEps);
  EXPECT_NEAR(*m.normalized(2, 0), 1.0, kEps);
  EXPECT_NEAR(*m.normalized(1, 0), 0.0, kEps);
}

// Class 2 is absent from the truth but predicted once; class 3 is in neither.
// truth 0 0 1 ; pred 2 0 1
TEST(Metrics, ClassesAbsentFromTruth) {
  const Metrics m = computeMetrics({0, 0, 1}, {2, 0, 1}, 4);
  EXPECT_NEAR(m.accuracy, 2.0 / 3.0, kEps);
  // class 2: support 0, predicted 1 -> recall undefined, precision 0, f1 0
  EXPECT_FALSE(m.per_class[2].recall.has_value());
  EXPECT_NEAR(*m.per_class[2].precision, 0.0, kEps);
  EXPECT_NEAR(*m.per_class[2].f1, 0.0, kEps);
  // class 3: nothing at all
  EXPECT_FALSE(m.per_class[3].recall.has_value());
  EXPECT_FALSE(m.per_class[3].precision.has_value());
  EXPECT_FALSE(m.per_class[3].f1.has_value());
  EXPECT_EQ(m.per_class[3].support, 0);
  EXPECT_EQ(m.per_class[3].predicted, 0);
  // balanced accuracy over classes 0 and 1 only: (1/2 + 1) / 2
  EXPECT_NEAR(*m.balanced_accuracy, 0.75, kEps);
  // precision: class0 1/1, class1 1/1, class2 0/1 -> 2/3
  EXPECT_NEAR(*m.macro_precision, 2.0 / 3.0, kEps);
  // f1: class0 2*1/(2+1), class1 1, class2 0 (class 3 left out)
  EXPECT_NEAR(*m.macro_f1, (2.0 / 3.0 + 1.0 + 0.0) / 3.0, kEps);
  // rows of classes without truth frames have no normalized values
  for (std::size_t c = 0; c < 4; ++c) {
    EXPECT_FALSE(m.normalized(2, c).has_value());
    EXPECT_FALSE(m.normalized(3, c).has_value());
  }
  EXPECT_NEAR(*m.normalized(0, 2), 0.5, kEps);
}

// A classifier that answers the majority class always: accuracy looks fine,
// balanced accuracy and macro F1 do not.
TEST(Metrics, MajorityClassifier) {
  std::vector<std::int32_t> truth(10, 0), pred(10, 0);
  truth[8] = 1;
  truth[9] = 2;
  const Metrics m = computeMetrics(truth, pred, 3);
  EXPECT_NEAR(m.accuracy, 0.8, kEps);
  EXPECT_NEAR(*m.balanced_accuracy, 1.0 / 3.0, kEps);
  // f1_0 = 2*8/(8+10) = 8/9; f1_1 = f1_2 = 0
  EXPECT_NEAR(*m.macro_f1, (8.0 / 9.0) / 3.0, kEps);
  EXPECT_NEAR(*m.macro_precision, 0.8, kEps);  // only class 0 predicted
}

TEST(Metrics, RowsSumToOne) {
  const Metrics m = computeMetrics({0, 1, 1, 2, 2, 2, 0}, {1, 1, 2, 2, 0, 2, 0}, 3);
  for (std::size_t r = 0; r < 3; ++r) {
    double s = 0.0;
    for (std::size_t c = 0; c < 3; ++c) s += *m.normalized(r, c);
    EXPECT_NEAR(s, 1.0, kEps);
  }
  std::int64_t total = 0;
  for (auto v : m.confusion) total += v;
  EXPECT_EQ(total, 7);
}

TEST(Metrics, BadInputsThrow) {
  EXPECT_THROW(computeMetrics({}, {}, 3), semloc::Error);
  EXPECT_THROW(computeMetrics({0, 1}, {0}, 3), semloc::Error);
  EXPECT_THROW(computeMetrics({0, 3}, {0, 1}, 3), semloc::Error);
  EXPECT_THROW(computeMetrics({0, -1}, {0, 1}, 3), semloc::Error);
  EXPECT_THROW(computeMetrics({0, 1}, {0, 7}, 3), semloc::Error);
  EXPECT_THROW(computeMetrics({0}, {0}, 0), semloc::Error);
  try {
    computeMetrics({0, 1, 5}, {0, 1, 1}, 3);
    FAIL() << "no throw";
  } catch (const semloc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
  }
}

// Only the labelled frames count (truth -1 is unlabelled): the metrics of
// the labelled subset, none when nothing is labelled.
TEST(Metrics, LabelledMetricsSkipUnlabelledFrames) {
  const auto m = semloc::labelledMetrics({0, -1, 1, -1, 2, 2}, {0, 2, 0, 1, 2, 1}, 3);
  ASSERT_TRUE(m.has_value());
  const Metrics expect = computeMetrics({0, 1, 2, 2}, {0, 0, 2, 1}, 3);
  EXPECT_EQ(m->n_frames, 4u);
  EXPECT_EQ(m->correct, 2);
  EXPECT_EQ(m->accuracy, expect.accuracy);
  EXPECT_EQ(m->balanced_accuracy, expect.balanced_accuracy);
  EXPECT_EQ(m->confusion, expect.confusion);
  EXPECT_FALSE(semloc::labelledMetrics({-1, -1}, {0, 1}, 3).has_value());
  EXPECT_FALSE(semloc::labelledMetrics({}, {}, 3).has_value());
  EXPECT_THROW(semloc::labelledMetrics({0, -1}, {0}, 3), semloc::Error);
  EXPECT_THROW(semloc::labelledMetrics({0, 1}, {0, 3}, 3), semloc::Error);
}
