#include "semloc/validation.hpp"

#include <gtest/gtest.h>

#include <set>

#include "semloc/error.hpp"
#include "semloc/registry.hpp"
#include "toy_histograms.hpp"

using namespace semloc;

TEST(Validation, StratifiedFoldsAreBalancedAndSeeded) {
  std::vector<std::int32_t> y;
  for (int i = 0; i < 23; ++i) y.push_back(0);
  for (int i = 0; i < 11; ++i) y.push_back(1);
  for (int i = 0; i < 4; ++i) y.push_back(2);
  const auto f = stratifiedFolds(y, 3, 5, 7);
  ASSERT_EQ(f.size(), y.size());
  std::vector<int> size(5, 0);
  std::vector<std::vector<int>> per(3, std::vector<int>(5, 0));
  for (std::size_t i = 0; i < y.size(); ++i) {
    ASSERT_GE(f[i], 0);
    ASSERT_LT(f[i], 5);
    ++size[f[i]];
    ++per[y[i]][f[i]];
  }
  for (int s : size) EXPECT_TRUE(s == 7 || s == 8) << s;  // 38 = 3*8 + 2*7
  for (int c = 0; c < 3; ++c) {
    int lo = 1 << 30, hi = 0;
    for (int v : per[c]) lo = std::min(lo, v), hi = std::max(hi, v);
    EXPECT_LE(hi - lo, 1) << "class " << c;
  }
  EXPECT_EQ(stratifiedFolds(y, 3, 5, 7), f);
  EXPECT_NE(stratifiedFolds(y, 3, 5, 8), f);
  EXPECT_THROW(stratifiedFolds(y, 3, 1, 7), Error);
  EXPECT_THROW(stratifiedFolds(y, 3, 39, 7), Error);
  EXPECT_THROW(stratifiedFolds({0, 5}, 3, 2, 7), Error);
}

TEST(Validation, CrossValidateKnnMatchesManualFolds) {
  auto t = semloc::test::toyData(3, 12, 8, 0.7, 5);
  const auto& info = ClassifierRegistry::instance().get("knn");
  const Params p = resolveParams(info.params, {"k=3"}, "knn");
  const auto r = crossValidate(t.x, t.y, 3, "knn", p, 4, 42);
  ASSERT_EQ(r.fold.size(), 4u);
  // redo fold by fold by hand
  const auto f = stratifiedFolds(t.y, 3, 4, 42);
  double sum = 0;
  std::size_t total_test = 0;
  for (int k = 0; k < 4; ++k) {
    std::vector<std::size_t> tr, te;
    std::vector<std::int32_t> ytr, yte;
    for (std::size_t i = 0; i < t.y.size(); ++i) {
      (f[i] == k ? te : tr).push_back(i);
      (f[i] == k ? yte : ytr).push_back(t.y[i]);
    }
    auto c = info.make(p);
    c->fit(selectRows(t.x, tr), ytr, 3);
    auto pred = c->predict(selectRows(t.x, te));
    std::size_t correct = 0;
    for (std::size_t i = 0; i < te.size(); ++i) correct += pred.label[i] == yte[i];
    EXPECT_DOUBLE_EQ(r.fold[k].accuracy, double(correct) / te.size());
    EXPECT_EQ(r.fold[k].test, te.size());
    EXPECT_EQ(r.fold[k].train, tr.size());
    sum += r.fold[k].accuracy;
    total_test += te.size();
  }
  EXPECT_EQ(total_test, t.y.size());
  EXPECT_DOUBLE_EQ(r.mean_accuracy, sum / 4);
  EXPECT_LT(r.mean_accuracy, 1.0);
  EXPECT_GT(r.mean_accuracy, 0.4);
  EXPECT_EQ(r.pooled.n_frames, t.y.size());
  const Json j = r.toJson(semloc::test::toHistogramSet(t, 3, "s").classes);
  EXPECT_EQ(j["per_fold"].size(), 4u);
  EXPECT_EQ(j["classes"][1], "HA");
  EXPECT_DOUBLE_EQ(j["mean_accuracy"].get<double>(), r.mean_accuracy);
}

TEST(Validation, CrossValidateSvmSeparable) {
  auto t = semloc::test::toyData(2, 10, 6, 0.0, 9);
  const auto& info = ClassifierRegistry::instance().get("svm");
  const auto r = crossValidate(t.x, t.y, 2, "svm", resolveParams(info.params, {"cv_folds=3"}, "svm"), 5, 1);
  EXPECT_EQ(r.mean_accuracy, 1.0);
  EXPECT_EQ(r.mean_balanced_accuracy, 1.0);
  EXPECT_EQ(r.std_accuracy, 0.0);
  EXPECT_TRUE(r.fold[0].fit_info.contains("C"));
}
