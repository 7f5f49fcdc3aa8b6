#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "semloc/error.hpp"
#include "semloc/plugins.hpp"
#include "semloc/registry.hpp"
#include "toy_histograms.hpp"

using namespace semloc;

static std::unique_ptr<Classifier> makeKnn(const std::vector<std::string>& overrides) {
  const auto& info = ClassifierRegistry::instance().get("knn");
  return info.make(resolveParams(info.params, overrides, "classifier knn"));
}

static Matrix rows(std::initializer_list<std::vector<float>> r) {
  Matrix m;
  for (const auto& v : r) {
    m.cols = v.size();
    m.data.insert(m.data.end(), v.begin(), v.end());
    ++m.rows;
  }
  return m;
}

TEST(Knn, HandMadeVoteAndTie) {
  // squared l2 distances from the query (0,0): 9, 1, 4, 2.25, 50
  const Matrix train = rows({{3, 0}, {1, 0}, {0, 2}, {0, 1.5f}, {5, 5}});
  const Matrix q = rows({{0, 0}});
  const std::vector<std::int32_t> y = {0, 1, 0, 1, 2};
  {
    auto knn = makeKnn({"k=3", "distance=l2"});  // neighbours 1,3,2: classes 1,1,0
    knn->fit(train, y, 3);
    auto p = knn->predict(q);
    EXPECT_EQ(p.label[0], 1);
    EXPECT_FLOAT_EQ(p.scores.row(0)[0], 1.0f / 3);
    EXPECT_FLOAT_EQ(p.scores.row(0)[1], 2.0f / 3);
    EXPECT_EQ(p.scores.row(0)[2], 0.0f);
    EXPECT_EQ(p.score_kind, "neighbour_fraction");
  }
  {
    // k=4: 2 votes each for classes 0 and 1; class 1 has the nearest member (d=1) -> 1,
    // although class 0 has the lower index and the earlier training row
    auto knn = makeKnn({"k=4", "distance=l2"});
    knn->fit(train, y, 3);
    auto p = knn->predict(q);
    EXPECT_EQ(p.label[0], 1);
    EXPECT_EQ(p.scores.row(0)[0], 0.5f);
    EXPECT_EQ(p.scores.row(0)[1], 0.5f);
    // same geometry, labels of the two classes swapped: now class 0 is nearest -> 0
    const std::vector<std::int32_t> swapped = {1, 0, 1, 0, 2};
    knn->fit(train, swapped, 3);
    EXPECT_EQ(knn->predict(q).label[0], 0);
  }
  {
    // k=5: 2/2/1, the tie again goes to class 1; k=10 is capped at the 5 training rows
    for (const char* k : {"k=5", "k=10"}) {
      auto knn = makeKnn({k, "distance=l2"});
      knn->fit(train, y, 3);
      auto p = knn->predict(q);
      EXPECT_EQ(p.label[0], 1) << k;
      EXPECT_FLOAT_EQ(p.scores.row(0)[2], 0.2f) << k;
    }
  }
}

TEST(Knn, EqualDistancesGoToTheEarlierTrainingRow) {
  const Matrix q = rows({{1, 1}});
  auto knn = makeKnn({"k=1", "distance=l2"});
  knn->fit(rows({{0, 1}, {1, 0}}), {0, 1}, 2);
  EXPECT_EQ(knn->predict(q).label[0], 0);
  knn->fit(rows({{1, 0}, {0, 1}}), {1, 0}, 2);
  EXPECT_EQ(knn->predict(q).label[0], 1);
}

TEST(Knn, Chi2DiffersFromL2ByHand) {
  // query (0, 0.2): l2^2 to A=(0.2,0) is 0.08, to B=(0,0.5) 0.09 -> A;
  // chi2 to A is 0.04/0.2 + 0.04/0.2 = 0.4, to B 0 (0/0 term) + 0.09/0.7 = 0.129 -> B
  const Matrix train = rows({{0.2f, 0}, {0, 0.5f}});
  const Matrix q = rows({{0, 0.2f}});
  auto l2 = makeKnn({"k=1", "distance=l2"});
  l2->fit(train, {0, 1}, 2);
  EXPECT_EQ(l2->predict(q).label[0], 0);
  auto chi2 = makeKnn({"k=1"});  // default distance chi2
  chi2->fit(train, {0, 1}, 2);
  EXPECT_EQ(chi2->predict(q).label[0], 1);
  EXPECT_EQ(chi2->fitInfo()["distance"], "chi2");
  EXPECT_EQ(chi2->fitInfo()["k"], 1);
}

TEST(Knn, RejectsBadInput) {
  EXPECT_THROW(makeKnn({"k=0"}), Error);
  EXPECT_THROW(makeKnn({"distance=cosine"}), Error);
  auto knn = makeKnn({});
  EXPECT_THROW(knn->fit(rows({{-1, 0}}), {0}, 1), Error);  // chi2 needs >= 0
  EXPECT_THROW(knn->fit(rows({{1, 0}}), {3}, 2), Error);   // label outside
  knn->fit(rows({{1, 0}}), {0}, 1);
  EXPECT_THROW(knn->predict(rows({{1, 0, 0}})), Error);
}

TEST(Knn, DefaultsAndThreadIndependence) {
  auto train = semloc::test::toyData(4, 30, 8, 0.5, 3), test = semloc::test::toyData(4, 20, 8, 0.5, 4);
  PredictionSet a, b;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    auto knn = makeKnn({});
    EXPECT_EQ(knn->fitInfo()["k"], 7);
    knn->fit(train.x, train.y, 4);
    a = knn->predict(test.x);
  }
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
    auto knn = makeKnn({});
    knn->fit(train.x, train.y, 4);
    b = knn->predict(test.x);
  }
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.scores.data, b.scores.data);
  std::size_t correct = 0;
  for (std::size_t i = 0; i < a.label.size(); ++i) correct += a.label[i] == test.y[i];
  EXPECT_GT(correct, a.label.size() / 2);
}
