#include "semloc/validation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>
#include <set>
#include <utility>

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

TEST(Validation, BlockFoldsAreContiguousBalancedBlocks) {
  for (std::size_t n : {2u, 5u, 7u, 10u, 38u, 101u, 200u})
    for (int folds : {2, 3, 4, 5, 7, 10}) {
      if (static_cast<std::size_t>(folds) > n) continue;
      const auto f = blockFolds(n, folds);
      ASSERT_EQ(f.size(), n);
      std::vector<int> size(folds, 0);
      for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(f[i], static_cast<int>(i * folds / n)) << n << " " << folds << " " << i;
        ASSERT_GE(f[i], 0);
        ASSERT_LT(f[i], folds);
        if (i > 0) {
          EXPECT_GE(f[i], f[i - 1]) << "not contiguous: n " << n << " folds " << folds << " i " << i;
          EXPECT_LE(f[i], f[i - 1] + 1) << "skips a fold: n " << n << " folds " << folds << " i " << i;
        }
        ++size[f[i]];
      }
      EXPECT_EQ(f.front(), 0);
      EXPECT_EQ(f.back(), folds - 1);
      const auto [lo, hi] = std::minmax_element(size.begin(), size.end());
      EXPECT_GE(*lo, 1) << "empty fold: n " << n << " folds " << folds;
      EXPECT_LE(*hi - *lo, 1) << "n " << n << " folds " << folds;
    }
  EXPECT_EQ(blockFolds(7, 3), (std::vector<int>{0, 0, 0, 1, 1, 2, 2}));
  EXPECT_EQ(blockFolds(3, 3), (std::vector<int>{0, 1, 2}));
  EXPECT_THROW(blockFolds(10, 1), Error);
  EXPECT_THROW(blockFolds(10, 0), Error);
  EXPECT_THROW(blockFolds(10, -2), Error);
  EXPECT_THROW(blockFolds(10, 11), Error);
  EXPECT_THROW(blockFolds(0, 2), Error);
}

TEST(Validation, MakeFoldsChoosesTheSplit) {
  std::vector<std::int32_t> y;
  for (int i = 0; i < 30; ++i) y.push_back(i % 3);
  EXPECT_EQ(makeFolds(y, 3, 4, "blocks", 7), blockFolds(y.size(), 4));
  EXPECT_EQ(makeFolds(y, 3, 4, "blocks", 8), blockFolds(y.size(), 4));  // seed unused
  EXPECT_EQ(makeFolds(y, 3, 4, "random", 7), stratifiedFolds(y, 3, 4, 7));
  EXPECT_NE(makeFolds(y, 3, 4, "random", 7), makeFolds(y, 3, 4, "blocks", 7));
  try {
    makeFolds(y, 3, 4, "Blocks", 7);
    ADD_FAILURE() << "no error for split Blocks";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'Blocks'"), std::string::npos) << m;
    EXPECT_NE(m.find("blocks, random"), std::string::npos) << m;
  }
  EXPECT_THROW(makeFolds(y, 3, 4, "", 7), Error);
  EXPECT_THROW(makeFolds(y, 3, 4, "stratified", 7), Error);
  EXPECT_NO_THROW(checkFoldSplit("blocks", "x"));
  EXPECT_NO_THROW(checkFoldSplit("random", "x"));
  EXPECT_THROW(checkFoldSplit("random ", "x"), Error);
  // the same rules as stratifiedFolds, for both splits
  for (const char* split : {"blocks", "random"}) {
    EXPECT_THROW(makeFolds(y, 3, 1, split, 7), Error) << split;
    EXPECT_THROW(makeFolds(y, 3, 31, split, 7), Error) << split;
    EXPECT_THROW(makeFolds({0, 5}, 3, 2, split, 7), Error) << split;
    EXPECT_THROW(makeFolds({0, -1}, 3, 2, split, 7), Error) << split;
  }
}

static void knnMatchesManualFolds(const std::string& split) {
  auto t = semloc::test::toyData(3, 12, 8, 0.7, 5);
  const auto& info = ClassifierRegistry::instance().get("knn");
  const Params p = resolveParams(info.params, {"k=3"}, "knn");
  const auto r = crossValidate(t.x, t.y, 3, "knn", p, 4, split, 42);
  ASSERT_EQ(r.fold.size(), 4u);
  EXPECT_EQ(r.split, split);
  // redo fold by fold by hand
  const auto f = split == "random" ? stratifiedFolds(t.y, 3, 4, 42) : blockFolds(t.y.size(), 4);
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
  EXPECT_EQ(j["split"], split);
  EXPECT_EQ(j["folds"], 4);
  EXPECT_DOUBLE_EQ(j["mean_accuracy"].get<double>(), r.mean_accuracy);
}

TEST(Validation, CrossValidateKnnMatchesManualRandomFolds) { knnMatchesManualFolds("random"); }
TEST(Validation, CrossValidateKnnMatchesManualBlockFolds) { knnMatchesManualFolds("blocks"); }

TEST(Validation, CrossValidateSvmSeparable) {
  auto t = semloc::test::toyData(2, 10, 6, 0.0, 9);
  const auto& info = ClassifierRegistry::instance().get("svm");
  for (const char* split : {"blocks", "random"}) {
    const auto r =
        crossValidate(t.x, t.y, 2, "svm", resolveParams(info.params, {"cv_folds=3"}, "svm"), 5, split, 1);
    EXPECT_EQ(r.mean_accuracy, 1.0) << split;
    EXPECT_EQ(r.mean_balanced_accuracy, 1.0) << split;
    EXPECT_EQ(r.std_accuracy, 0.0) << split;
    EXPECT_TRUE(r.fold[0].fit_info.contains("C")) << split;
    EXPECT_EQ(r.fold[0].fit_info["cv"]["split"], "blocks") << "the svm's own default";
    EXPECT_EQ(r.toJson(semloc::test::toHistogramSet(t, 2, "s").classes)["split"], split);
  }
  EXPECT_THROW(crossValidate(t.x, t.y, 2, "svm", resolveParams(info.params, {}, "svm"), 5, "shuffle", 1), Error);
}

// A synthetic walk: 40 segments of 5 consecutive frames. Every segment has a
// class and its own random histogram; its frames are that histogram plus tiny
// noise. Segments of one class are no more alike than segments of different
// classes, so the only way to be right about a frame is to have seen one of
// its own segment's frames: exactly the leak of random folds within one
// sequence. Contiguous blocks (40 frames each, whole segments) cannot leak.
static semloc::test::Toy walk(int n_classes, std::uint32_t seed) {
  constexpr int kSegments = 40, kLength = 5;
  constexpr std::size_t kDim = 16;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::int32_t> cls(kSegments);
  for (int s = 0; s < kSegments; ++s) cls[s] = s % n_classes;
  for (std::size_t i = cls.size(); i > 1; --i) std::swap(cls[i - 1], cls[rng() % i]);
  semloc::test::Toy t;
  t.x.cols = kDim;
  for (int s = 0; s < kSegments; ++s) {
    std::vector<double> base(kDim);
    for (auto& b : base) b = u(rng);
    for (int k = 0; k < kLength; ++k) {
      std::vector<double> h(kDim);
      double sum = 0.0;
      for (std::size_t d = 0; d < kDim; ++d) sum += h[d] = base[d] + 0.005 * u(rng);
      for (double v : h) t.x.data.push_back(static_cast<float>(v / sum));
      t.y.push_back(cls[s]);
      ++t.x.rows;
    }
  }
  return t;
}

TEST(Validation, BlocksExposeTheLeakOfNearDuplicateFrames) {
  const auto t = walk(4, 3);
  ASSERT_EQ(t.x.rows, 200u);
  const auto& info = ClassifierRegistry::instance().get("knn");
  const Params p = resolveParams(info.params, {"k=1"}, "knn");
  const auto random = crossValidate(t.x, t.y, 4, "knn", p, 5, "random", 1);
  const auto blocks = crossValidate(t.x, t.y, 4, "knn", p, 5, "blocks", 1);
  std::cout << "walk, knn k=1, 5 folds: random " << random.mean_accuracy << ", blocks " << blocks.mean_accuracy
            << "\n";
  EXPECT_GT(random.mean_accuracy, 0.9) << "random folds leak the segment-mates of every held-out frame";
  EXPECT_GT(random.pooled.balanced_accuracy.value(), 0.9);
  EXPECT_LT(blocks.mean_accuracy, 0.5) << "blocks hold whole segments: chance level (0.25) expected";
  EXPECT_LT(blocks.pooled.balanced_accuracy.value(), 0.5);
  EXPECT_GT(random.mean_accuracy - blocks.mean_accuracy, 0.4);
  // other seeds of the random folds leak just as much
  for (std::uint64_t seed : {2u, 3u})
    EXPECT_GT(crossValidate(t.x, t.y, 4, "knn", p, 5, "random", seed).mean_accuracy, 0.9) << seed;
}

// Blocks of a sequence may hold one room only: a fold's training part then
// lacks that class and its test part holds nothing else. Every classifier is
// still fitted with the full class count and predicts; the fold scores 0.
TEST(Validation, ClassAbsentFromABlockFoldsTrainingPart) {
  // class 2 first (frames 0-9), then classes 0 and 1 alternating (10-29)
  const auto t = semloc::test::classFirst(semloc::test::toyData(3, 10, 8, 0.0, 3), 2);
  const auto f = makeFolds(t.y, 3, 3, "blocks", 1);
  for (std::size_t i = 0; i < t.y.size(); ++i) ASSERT_EQ(f[i] == 0, t.y[i] == 2) << i;
  for (const auto& [name, overrides] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"knn", {"k=1"}}, {"svm", {"cv_folds=0"}}, {"svm", {"cv_folds=3"}}}) {
    SCOPED_TRACE(name + (overrides.empty() ? "" : " " + overrides[0]));
    const auto& info = ClassifierRegistry::instance().get(name);
    ValidationResult r;
    ASSERT_NO_THROW(r = crossValidate(t.x, t.y, 3, name, resolveParams(info.params, overrides, name), 3, "blocks", 1));
    ASSERT_EQ(r.fold.size(), 3u);
    EXPECT_EQ(r.fold[0].test, 10u);
    EXPECT_EQ(r.fold[0].accuracy, 0.0) << "class 2 is never predicted without training rows";
    EXPECT_EQ(r.fold[0].balanced_accuracy, 0.0) << "mean recall over the classes of the test part: class 2 only";
    EXPECT_EQ(r.fold[1].accuracy, 1.0);
    EXPECT_EQ(r.fold[2].accuracy, 1.0);
    EXPECT_EQ(r.fold[1].balanced_accuracy, 1.0);
    EXPECT_EQ(r.pooled.n_classes, 3u);
    EXPECT_EQ(r.pooled.count(2, 2), 0);
    EXPECT_EQ(r.pooled.count(2, 0) + r.pooled.count(2, 1), 10);
    EXPECT_EQ(r.pooled.count(0, 0) + r.pooled.count(1, 1), 20);
    if (name == "svm") {
      EXPECT_FALSE(r.fold[0].fit_info["n_sv_per_class"].contains("2"));
    }
  }
}

TEST(Validation, FoldWhoseTrainingPartHasOneClassNamesTheFold) {
  auto t = semloc::test::toyData(2, 15, 6, 0.0, 4);  // 30 rows, classes alternating
  for (std::size_t i = 0; i < t.y.size(); ++i) t.y[i] = i < 20 ? 0 : 1;
  const auto& svm = ClassifierRegistry::instance().get("svm");
  try {
    crossValidate(t.x, t.y, 2, "svm", resolveParams(svm.params, {"cv_folds=0"}, "svm"), 3, "blocks", 1);
    ADD_FAILURE() << "no error: fold 2 trains on class 0 only";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("fold 2 (blocks, training part holds 1 of 2 classes)"), std::string::npos) << m;
  }
  // knn fits one class
  const auto& knn = ClassifierRegistry::instance().get("knn");
  const auto r = crossValidate(t.x, t.y, 2, "knn", resolveParams(knn.params, {"k=1"}, "knn"), 3, "blocks", 1);
  EXPECT_EQ(r.fold[2].accuracy, 0.0);
}

// scikit-learn's compute_class_weight("balanced", classes=[0, 2], y=[0, 0, 0, 2]) is [0.6667, 2]:
// n / (classes present * count), classes with no row left out.
TEST(Validation, BalancedClassWeightsAreScikitLearns) {
  std::vector<int> label{7};
  std::vector<double> weight{0.5};
  balancedClassWeights({3, 0, 1}, 4, label, weight);  // appends after what is there
  ASSERT_EQ(label, (std::vector<int>{7, 0, 2}));
  ASSERT_EQ(weight.size(), 3u);
  EXPECT_DOUBLE_EQ(weight[1], 4.0 / 6.0);
  EXPECT_DOUBLE_EQ(weight[2], 2.0);
  label.clear();
  weight.clear();
  balancedClassWeights({2, 2, 2}, 6, label, weight);  // balanced classes: all 1
  EXPECT_EQ(weight, (std::vector<double>{1.0, 1.0, 1.0}));
}

TEST(Validation, ParseGridNamesTheOwnerAndTheItem) {
  EXPECT_EQ(parseGrid("0.5,1, 2", "train", "--fusion-weights"), (std::vector<double>{0.5, 1.0, 2.0}));
  for (const char* bad : {"", "1,0", "1,-2", "1,x", "1,,2", "nan", "inf"}) {
    try {
      parseGrid(bad, "train", "--fusion-weights");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("train: --fusion-weights"), std::string::npos) << e.what();
    }
  }
}
