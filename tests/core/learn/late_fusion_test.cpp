#include "semloc/late_fusion.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "semloc/error.hpp"
#include "test_support.hpp"
#include "toy_histograms.hpp"

using namespace semloc;

TEST(LateFusion, GeometricMeanByHand) {
  const float a[] = {0.5f, 0.5f, 0.0f}, b[] = {0.8f, 0.2f, 0.0f};
  auto f = geometricMean({a, b}, {0.5, 0.5}, 3);
  // sqrt(0.4) : sqrt(0.1) = 2 : 1; a class no model supports stays 0
  EXPECT_NEAR(f[0], 2.0 / 3.0, 1e-6);
  EXPECT_NEAR(f[1], 1.0 / 3.0, 1e-6);
  EXPECT_EQ(f[2], 0.0f);
  // weight 1 on one model: that model's row
  f = geometricMean({a, b}, {0.0, 1.0}, 3);
  EXPECT_NEAR(f[0], 0.8, 1e-6);
  EXPECT_NEAR(f[1], 0.2, 1e-6);
  // a class one model rules out (0) is floored, not vetoed, when the other supports it
  const float c[] = {0.0f, 0.5f, 0.5f};
  f = geometricMean({a, c}, {0.5, 0.5}, 3);
  EXPECT_NEAR(f[1], 1.0, 1e-5);
  EXPECT_GT(f[0], 0.0f);
  EXPECT_GT(f[2], 0.0f);
}

namespace {

struct Member {
  ModelInfo info;
  PredictionArtifact pred;
};

Member member(const HistogramSet& train, const HistogramSet& test) {
  Model m = trainModel(train, "train.h5", "svm", resolveClassifierParams("svm", {"cv_folds=3"}, 1), {});
  Member out;
  out.info = m.info;
  static_cast<SequenceHeader&>(out.pred) = test;
  out.pred.classifier = "svm";
  out.pred.predictions = predictCalibrated(m, test.histograms);
  out.pred.prov.inputs = Json::array({{{"path", "m.h5"}, {"xxh3_64", "hash-" + train.feature}}});
  return out;
}

}  // namespace

TEST(LateFusion, WeightsFromOutOfFoldScoresAndScoresSumToOne) {
  auto tr1 = test::toHistogramSet(test::toyData(3, 12, 8, 0.6, 5), 3, "train");
  auto tr2 = test::toHistogramSet(test::toyData(3, 12, 6, 0.8, 6), 3, "train");
  tr2.feature = "fpfh";
  auto te1 = test::toHistogramSet(test::toyData(3, 8, 8, 0.6, 7), 3, "test");
  auto te2 = test::toHistogramSet(test::toyData(3, 8, 6, 0.8, 8), 3, "test");
  const Member a = member(tr1, te1), b = member(tr2, te2);
  const std::vector<double> grid = {0.5, 1, 2};
  const auto r = lateFusion({a.pred, b.pred}, {"pa.h5", "pb.h5"}, {a.info, b.info}, {"ma.h5", "mb.h5"},
                            {"hash-shot", "hash-fpfh"}, grid);
  ASSERT_EQ(r.table.size(), 3u);
  EXPECT_EQ(r.relative[0], 1.0);
  EXPECT_NEAR(r.weights[0] + r.weights[1], 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(r.weights[1] / r.weights[0], r.relative[1]);
  // the chosen weight is the table's best (accuracy, then log-likelihood)
  double best_acc = -1, best_ll = 0, best_w = 0;
  for (const auto& row : r.table) {
    const double acc = row["oof_accuracy"].get<double>(), ll = row["oof_log_likelihood"].get<double>(),
                 w = row["weights"][1].get<double>();
    if (acc > best_acc || (acc == best_acc && ll > best_ll)) {
      best_acc = acc;
      best_ll = ll;
      best_w = w;
    }
  }
  EXPECT_EQ(r.relative[1], best_w) << r.table.dump();
  EXPECT_EQ(r.oof_accuracy, best_acc);
  const auto& s = r.fused.predictions.scores;
  ASSERT_EQ(s.rows, te1.frames.size());
  for (std::size_t i = 0; i < s.rows; ++i) {
    double sum = 0;
    for (std::size_t c = 0; c < s.cols; ++c) sum += s.row(i)[c];
    EXPECT_NEAR(sum, 1.0, 1e-5);
    const auto expect = geometricMean({a.pred.predictions.scores.row(i), b.pred.predictions.scores.row(i)}, r.weights, 3);
    EXPECT_EQ(std::vector<float>(s.row(i), s.row(i) + 3), expect);
  }
  EXPECT_EQ(r.fused.predictions.score_kind, kCalibratedKind);
  EXPECT_EQ(r.fused.frames.id, te1.frames.id);
}

TEST(LateFusion, BadInputsAreRefusedNamingTheFile) {
  auto tr1 = test::toHistogramSet(test::toyData(3, 8, 8, 0.6, 5), 3, "train");
  auto tr2 = tr1;
  tr2.feature = "fpfh";
  auto te = test::toHistogramSet(test::toyData(3, 4, 8, 0.6, 7), 3, "test");
  const Member a = member(tr1, te), b = member(tr2, te);
  const std::vector<double> grid = {1};
  auto fuse = [&](const Member& x, const Member& y, const std::vector<std::string>& hashes) {
    return test::errorOf(
        [&] { lateFusion({x.pred, y.pred}, {"pa.h5", "pb.h5"}, {x.info, y.info}, {"ma.h5", "mb.h5"}, hashes, grid); });
  };
  // models given in the other order than their predictions
  auto e = fuse(a, b, {"hash-fpfh", "hash-shot"});
  EXPECT_NE(e.find("pa.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("was not made with the model ma.h5"), std::string::npos) << e;
  // uncalibrated scores
  Member raw = b;
  raw.pred.predictions.score_kind = "decision";
  e = fuse(a, raw, {"hash-shot", "hash-fpfh"});
  EXPECT_NE(e.find("pb.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("not calibrated"), std::string::npos) << e;
  // no out-of-fold predictions in a model
  Member nocal = b;
  nocal.info.calibration.reset();
  e = fuse(a, nocal, {"hash-shot", "hash-fpfh"});
  EXPECT_NE(e.find("mb.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("out-of-fold"), std::string::npos) << e;
  // other frames
  Member other = b;
  std::swap(other.pred.frames.id[0], other.pred.frames.id[1]);
  e = fuse(a, other, {"hash-shot", "hash-fpfh"});
  EXPECT_NE(e.find("pb.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("same frames"), std::string::npos) << e;
  // a model of another training walk
  Member walk = b;
  walk.info.train_ids[0] = "elsewhere";
  e = fuse(a, walk, {"hash-shot", "hash-fpfh"});
  EXPECT_NE(e.find("mb.h5"), std::string::npos) << e;
  // one member only
  e = test::errorOf([&] { lateFusion({a.pred}, {"pa.h5"}, {a.info}, {"ma.h5"}, {"hash-shot"}, grid); });
  EXPECT_NE(e.find("at least 2"), std::string::npos) << e;
}
