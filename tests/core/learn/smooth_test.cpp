#include "semloc/smooth.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "semloc/error.hpp"
#include "semloc/metrics.hpp"

using namespace semloc;

namespace {

std::vector<std::size_t> identity(std::size_t n) {
  std::vector<std::size_t> o(n);
  for (std::size_t i = 0; i < n; ++i) o[i] = i;
  return o;
}

/// Rows of scores (C per row) with raw labels = argmax (ties: lowest).
PredictionSet predictions(const std::vector<std::vector<float>>& rows, const std::string& kind) {
  PredictionSet p;
  p.score_kind = kind;
  p.scores.cols = rows.empty() ? 0 : rows[0].size();
  for (const auto& r : rows) {
    std::size_t best = 0;
    for (std::size_t c = 1; c < r.size(); ++c)
      if (r[c] > r[best]) best = c;
    p.label.push_back(static_cast<std::int32_t>(best));
    p.scores.data.insert(p.scores.data.end(), r.begin(), r.end());
    ++p.scores.rows;
  }
  return p;
}

/// Random rows of a score kind: votes are integers (one-vs-one: C(C-1)/2 in
/// all), the others fractions summing to 1.
std::vector<float> randomRow(std::mt19937& rng, int C, const std::string& kind) {
  std::vector<float> r(static_cast<std::size_t>(C), 0.0f);
  if (kind == "votes") {
    std::uniform_int_distribution<int> cls(0, C - 1);
    for (int v = 0; v < C * (C - 1) / 2; ++v) r[static_cast<std::size_t>(cls(rng))] += 1.0f;
  } else {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double sum = 0.0;
    std::vector<double> d(r.size());
    for (auto& x : d) sum += x = u(rng) * u(rng);
    for (std::size_t c = 0; c < r.size(); ++c) r[c] = static_cast<float>(d[c] / sum);
  }
  return r;
}

std::vector<std::int32_t> runs(const std::vector<std::pair<int, int>>& class_length) {
  std::vector<std::int32_t> l;
  for (auto [c, n] : class_length) l.insert(l.end(), static_cast<std::size_t>(n), c);
  return l;
}

bool sameRows(const PredictionSet& a, const PredictionSet& b, std::size_t rows) {
  if (a.scores.cols != b.scores.cols || a.label.size() < rows || b.label.size() < rows) return false;
  for (std::size_t r = 0; r < rows; ++r)
    if (a.label[r] != b.label[r]) return false;
  return std::memcmp(a.scores.data.data(), b.scores.data.data(), rows * a.scores.cols * sizeof(float)) == 0;
}

}  // namespace

// ------------------------------------------------------------ the Markov chain

TEST(Smooth, TransitionMatrixCountsPairsPlusPrior) {
  // pairs: (0,0) x1, (0,1) x1, (1,1) x2, (1,0) x1; class 2 never seen
  const std::vector<std::int32_t> l = {0, 0, 1, 1, 1, 0};
  const auto a = transitionMatrix(l, 3, 1.0);
  ASSERT_EQ(a.size(), 9u);
  const double want[9] = {2 / 5., 2 / 5., 1 / 5., 2 / 6., 3 / 6., 1 / 6., 1 / 3., 1 / 3., 1 / 3.};
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(a[i], want[i]) << "cell " << i;
  // no prior: plain frequencies, and the unseen class still gets a uniform row
  const auto b = transitionMatrix(l, 3, 0.0);
  const double want0[9] = {0.5, 0.5, 0, 1 / 3., 2 / 3., 0, 1 / 3., 1 / 3., 1 / 3.};
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(b[i], want0[i]) << "cell " << i;
  // a larger prior pulls every row towards uniform
  const auto c = transitionMatrix(l, 3, 10.0);
  EXPECT_DOUBLE_EQ(c[0], 11 / 32.);
  EXPECT_DOUBLE_EQ(c[2], 10 / 32.);
}

TEST(Smooth, TransitionMatrixBreaksAtUnlabelledFrames) {
  // 0 0 | 1 1: the only pairs are (0,0) and (1,1); (0,1) spans the unlabelled frame
  const auto a = transitionMatrix({0, 0, -1, 1, 1}, 2, 0.0);
  EXPECT_DOUBLE_EQ(a[0], 1.0);
  EXPECT_DOUBLE_EQ(a[1], 0.0);
  EXPECT_DOUBLE_EQ(a[2], 0.0);
  EXPECT_DOUBLE_EQ(a[3], 1.0);
  // the same labels without the gap do count (0,1)
  const auto b = transitionMatrix({0, 0, 1, 1}, 2, 0.0);
  EXPECT_DOUBLE_EQ(b[0], 0.5);
  EXPECT_DOUBLE_EQ(b[1], 0.5);
  // a class seen only beside unlabelled frames has no pair: uniform row
  const auto c = transitionMatrix({1, 1, -1, 0, -1}, 2, 0.0);
  EXPECT_DOUBLE_EQ(c[0], 0.5);
  EXPECT_DOUBLE_EQ(c[1], 0.5);
  EXPECT_DOUBLE_EQ(c[3], 1.0);
}

TEST(Smooth, InitialDistributionIsFrequencyPlusPrior) {
  const auto pi = initialDistribution({0, 0, 1, -1, 0}, 3, 1.0);
  ASSERT_EQ(pi.size(), 3u);
  EXPECT_DOUBLE_EQ(pi[0], 4 / 7.);
  EXPECT_DOUBLE_EQ(pi[1], 2 / 7.);
  EXPECT_DOUBLE_EQ(pi[2], 1 / 7.);
  const auto u = initialDistribution({-1, -1}, 4, 0.0);
  for (double v : u) EXPECT_DOUBLE_EQ(v, 0.25);
}

TEST(Smooth, ChainArgumentsAreChecked) {
  EXPECT_THROW(transitionMatrix({0, 3}, 3, 1.0), Error);
  EXPECT_THROW(transitionMatrix({0, 1}, 3, -0.5), Error);
  EXPECT_THROW(transitionMatrix({0, 1}, 0, 1.0), Error);
  EXPECT_THROW(initialDistribution({0, 5}, 3, 1.0), Error);
  EXPECT_THROW(initialDistribution({0}, 3, std::nan("")), Error);
}

// ------------------------------------------------------------ emissions

TEST(Smooth, ScoresToDistribution) {
  const float votes[3] = {2, 1, 0};
  auto e = scoresToDistribution(votes, 3, "votes", 0.0);
  EXPECT_DOUBLE_EQ(e[0], 2 / 3.);
  EXPECT_DOUBLE_EQ(e[1], 1 / 3.);
  EXPECT_DOUBLE_EQ(e[2], 0.0);
  e = scoresToDistribution(votes, 3, "votes", 0.1);  // floor, then renormalized
  EXPECT_NEAR(e[0], (2 / 3.) / (1.1), 1e-12);
  EXPECT_NEAR(e[2], 0.1 / 1.1, 1e-12);
  EXPECT_NEAR(e[0] + e[1] + e[2], 1.0, 1e-12);
  const float none[3] = {0, 0, 0};
  for (double v : scoresToDistribution(none, 3, "votes", 0.0)) EXPECT_DOUBLE_EQ(v, 1 / 3.);
  const float prob[3] = {0.25f, 0.75f, 0.0f};
  e = scoresToDistribution(prob, 3, "probability", 0.0);
  EXPECT_DOUBLE_EQ(e[0], 0.25);
  EXPECT_DOUBLE_EQ(e[1], 0.75);
  e = scoresToDistribution(prob, 3, "neighbour_fraction", 0.05);
  EXPECT_NEAR(e[2], 0.05 / 1.05, 1e-9);
  EXPECT_GT(e[2], 0.0) << "no class is ever impossible";
  EXPECT_THROW(scoresToDistribution(prob, 3, "hmm_filtered", 0.01), Error);
  EXPECT_THROW(scoresToDistribution(prob, 3, "decision", 0.01), Error);
  const float neg[2] = {-1, 2};
  EXPECT_THROW(scoresToDistribution(neg, 2, "votes", 0.01), Error);
}

// ------------------------------------------------------------ the filter

// The forward recursion by hand on two classes with an asymmetric transition
// matrix (A^T alpha, not A alpha) and a non-uniform initial distribution.
TEST(Smooth, HmmForwardRecursionByHand) {
  OnlineSmoother s("hmm", 2, {0.9, 0.1, 0.3, 0.7}, {0.2, 0.8}, SmoothOptions{1.0, 0.0, 5});
  const float e0[2] = {0.6f, 0.4f}, e1[2] = {0.5f, 0.5f}, e2[2] = {0.9f, 0.1f};
  // alpha_0 = pi . e_0 = (0.12, 0.32) / 0.44
  auto r = s.step(e0, 0, "probability");
  const double a0 = 0.12 / 0.44, b0 = 0.32 / 0.44;
  EXPECT_EQ(r.label, 1);
  EXPECT_NEAR(r.scores[0], a0, 1e-6);
  EXPECT_NEAR(r.scores[1], b0, 1e-6);
  // alpha_1 = (A^T alpha_0) . e_1
  r = s.step(e1, 0, "probability");
  double a1 = (0.9 * a0 + 0.3 * b0) * 0.5, b1 = (0.1 * a0 + 0.7 * b0) * 0.5;
  double z = a1 + b1;
  a1 /= z;
  b1 /= z;
  EXPECT_NEAR(r.scores[0], a1, 1e-6);
  EXPECT_NEAR(r.scores[1], b1, 1e-6);
  EXPECT_EQ(r.label, a1 > b1 ? 0 : 1);
  r = s.step(e2, 1, "probability");
  double a2 = (0.9 * a1 + 0.3 * b1) * 0.9f, b2 = (0.1 * a1 + 0.7 * b1) * 0.1f;
  z = a2 + b2;
  EXPECT_NEAR(r.scores[0], a2 / z, 1e-6);
  EXPECT_EQ(r.label, 0);
  // reset: the next frame is a first frame again
  s.reset();
  r = s.step(e0, 0, "probability");
  EXPECT_NEAR(r.scores[0], a0, 1e-6);
  // argmax ties go to the lowest index
  OnlineSmoother t("hmm", 3, {1 / 3., 1 / 3., 1 / 3., 1 / 3., 1 / 3., 1 / 3., 1 / 3., 1 / 3., 1 / 3.},
                   {1 / 3., 1 / 3., 1 / 3.});
  const float flat[3] = {0, 1, 1};
  EXPECT_EQ(t.step(flat, 2, "votes").label, 1);
}

namespace {
// Training sequence: long runs, so transitions are sticky.
std::vector<std::int32_t> trainRuns() { return runs({{0, 20}, {1, 20}, {2, 20}, {0, 10}}); }

// 12 frames of room 0 with an outlier at frame 5 (looks like room 1), then 12
// frames of room 1.
PredictionSet outlierThenChange() {
  std::vector<std::vector<float>> rows;
  for (int t = 0; t < 12; ++t)
    rows.push_back(t == 5 ? std::vector<float>{0.25f, 0.65f, 0.10f} : std::vector<float>{0.70f, 0.20f, 0.10f});
  for (int t = 0; t < 12; ++t) rows.push_back({0.15f, 0.75f, 0.10f});
  return predictions(rows, "neighbour_fraction");
}
}  // namespace

TEST(Smooth, HmmCorrectsAnOutlierAndFollowsARoomChange) {
  const auto l = trainRuns();
  const auto a = transitionMatrix(l, 3, 1.0), pi = initialDistribution(l, 3, 1.0);
  const PredictionSet p = outlierThenChange();
  ASSERT_EQ(p.label[5], 1) << "the raw prediction is wrong at the outlier";
  const PredictionSet s = smoothSequence(p, identity(p.label.size()), "hmm", a, pi);
  EXPECT_EQ(s.score_kind, "hmm_filtered");
  for (int t = 0; t < 12; ++t) EXPECT_EQ(s.label[t], 0) << "frame " << t;
  // the room change is followed within 3 frames, and for good
  int first = -1;
  for (int t = 12; t < 24; ++t)
    if (s.label[t] == 1 && first < 0) first = t;
  ASSERT_GE(first, 12);
  EXPECT_LE(first, 14);
  for (int t = first; t < 24; ++t) EXPECT_EQ(s.label[t], 1) << "frame " << t;
  for (std::size_t r = 0; r < s.label.size(); ++r) {
    double sum = 0;
    for (std::size_t c = 0; c < 3; ++c) sum += s.scores.row(r)[c];
    EXPECT_NEAR(sum, 1.0, 1e-5) << "filtered scores are a distribution";
  }
  // with no memory of the training sequence (uniform transitions) the outlier stays
  const std::vector<double> flat(9, 1 / 3.);
  const PredictionSet f = smoothSequence(p, identity(p.label.size()), "hmm", flat, pi);
  EXPECT_EQ(f.label[5], 1);
}

TEST(Smooth, WindowCorrectsAnOutlierAndFollowsARoomChange) {
  const auto l = trainRuns();
  const auto a = transitionMatrix(l, 3, 1.0), pi = initialDistribution(l, 3, 1.0);
  const PredictionSet p = outlierThenChange();
  const PredictionSet s = smoothSequence(p, identity(p.label.size()), "window", a, pi, SmoothOptions{1.0, 0.01, 5});
  EXPECT_EQ(s.score_kind, "window_votes");
  for (int t = 0; t < 12; ++t) EXPECT_EQ(s.label[t], 0) << "frame " << t;
  // last 5 raw labels: 0 0 0 0 1 at frame 12, 0 0 0 1 1 at 13, 0 0 1 1 1 at 14
  EXPECT_EQ(s.label[12], 0);
  EXPECT_EQ(s.label[13], 0);
  for (int t = 14; t < 24; ++t) EXPECT_EQ(s.label[t], 1) << "frame " << t;
  EXPECT_FLOAT_EQ(s.scores.row(13)[0], 0.6f);
  EXPECT_FLOAT_EQ(s.scores.row(13)[1], 0.4f);
  EXPECT_FLOAT_EQ(s.scores.row(13)[2], 0.0f);
  EXPECT_FLOAT_EQ(s.scores.row(0)[0], 1.0f) << "one frame so far: its own vote";
}

TEST(Smooth, WindowTiesGoToTheMostRecentLabel) {
  const std::vector<double> a = {0.5, 0.5, 0.5, 0.5}, pi = {0.5, 0.5};
  const float dummy[2] = {0.5f, 0.5f};
  auto last = [&](const std::vector<std::int32_t>& raw) {
    OnlineSmoother s("window", 2, a, pi, SmoothOptions{1.0, 0.01, 4});
    SmoothStep r;
    for (auto l : raw) r = s.step(dummy, l, "votes");
    return r.label;
  };
  EXPECT_EQ(last({0, 0, 1, 1}), 1);
  EXPECT_EQ(last({1, 1, 0, 0}), 0);
  EXPECT_EQ(last({0, 1, 1, 0}), 0) << "0 was seen last";
  EXPECT_EQ(last({1, 0, 0, 1}), 1);
  EXPECT_EQ(last({0, 1}), 1);
  EXPECT_EQ(last({1, 1, 1, 0, 0, 0}), 0) << "only the last 4 frames vote";
  EXPECT_EQ(last({0, 0, 0, 1, 0, 1, 1}), 1) << "the last 4 are 1 0 1 1 (all 7 would say 0)";
}

TEST(Smooth, NoneCopies) {
  const PredictionSet p = outlierThenChange();
  const auto a = transitionMatrix(trainRuns(), 3, 1.0), pi = initialDistribution(trainRuns(), 3, 1.0);
  const PredictionSet s = smoothSequence(p, identity(p.label.size()), "none", a, pi);
  EXPECT_EQ(s.label, p.label);
  EXPECT_EQ(s.scores.data, p.scores.data);
  EXPECT_EQ(s.score_kind, p.score_kind);
}

// Frame t never depends on frames after t: the output of rows 0..t is the same
// bytes when the sequence stops after t and when rows > t are other rows.
TEST(Smooth, CausalityForHmmAndWindow) {
  const int C = 4;
  const std::size_t N = 40;
  const auto l = runs({{0, 9}, {3, 5}, {1, 12}, {2, 7}, {0, 4}, {3, 6}});
  const auto a = transitionMatrix(l, C, 0.5), pi = initialDistribution(l, C, 0.5);
  for (const std::string kind : {"votes", "neighbour_fraction", "probability"})
    for (const std::string method : {"hmm", "window"})
      for (std::uint32_t seed = 1; seed <= 5; ++seed) {
        std::mt19937 rng(seed);
        std::vector<std::vector<float>> rows;
        for (std::size_t i = 0; i < N; ++i) rows.push_back(randomRow(rng, C, kind));
        const PredictionSet full = predictions(rows, kind);
        const SmoothOptions o{0.5, 0.02, 3};
        const PredictionSet sf = smoothSequence(full, identity(N), method, a, pi, o);
        for (std::size_t t : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{20}, N - 2}) {
          auto cut = rows;
          cut.resize(t + 1);
          const PredictionSet st = smoothSequence(predictions(cut, kind), identity(t + 1), method, a, pi, o);
          EXPECT_TRUE(sameRows(sf, st, t + 1)) << method << " " << kind << " seed " << seed << " truncated at " << t;
          auto other = rows;
          for (std::size_t i = t + 1; i < N; ++i) other[i] = randomRow(rng, C, kind);
          const PredictionSet so = smoothSequence(predictions(other, kind), identity(N), method, a, pi, o);
          EXPECT_TRUE(sameRows(sf, so, t + 1)) << method << " " << kind << " seed " << seed << " rows > " << t
                                               << " replaced";
        }
      }
}

// ------------------------------------------------------------ order and resets

TEST(Smooth, FrameOrderSortsByTimestampStably) {
  using T = std::optional<double>;
  EXPECT_EQ(frameOrder({T(3.0), T(1.0), T(2.0), T(1.0), T(0.5)}), (std::vector<std::size_t>{4, 1, 3, 2, 0}));
  EXPECT_EQ(frameOrder({T(), T(), T()}), (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(frameOrder({}), (std::vector<std::size_t>{}));
  EXPECT_THROW(frameOrder({T(1.0), T(), T(2.0)}), Error);
  EXPECT_THROW(frameOrder({T(), T(1.0)}), Error);
  EXPECT_THROW(frameOrder({T(1.0), T(std::nan(""))}), Error);
}

TEST(Smooth, ResetsAtGaps) {
  using T = std::optional<double>;
  const std::vector<T> ts = {T(10.0), T(0.0), T(11.0), T(1.0), T(30.0)};
  const auto order = frameOrder(ts);  // 1 3 0 2 4: times 0 1 10 11 30
  ASSERT_EQ(order, (std::vector<std::size_t>{1, 3, 0, 2, 4}));
  EXPECT_EQ(resetsAtGaps(ts, order, 5.0), (std::vector<bool>{false, false, true, false, true}));
  EXPECT_EQ(resetsAtGaps(ts, order, 9.0), (std::vector<bool>{false, false, false, false, true}));
  EXPECT_EQ(resetsAtGaps(ts, order, 0.0), (std::vector<bool>(5, false))) << "0: never";
}

// The order is the frame order (results land at each row's own index), and a
// reset makes the rest of the sequence a fresh one.
TEST(Smooth, SequenceFollowsOrderAndResets) {
  const int C = 3;
  const std::size_t N = 24;
  const auto l = trainRuns();
  const auto a = transitionMatrix(l, C, 1.0), pi = initialDistribution(l, C, 1.0);
  std::mt19937 rng(9);
  std::vector<std::vector<float>> rows;
  for (std::size_t i = 0; i < N; ++i) rows.push_back(randomRow(rng, C, "neighbour_fraction"));
  std::vector<std::size_t> order = identity(N);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<std::vector<float>> sorted;
  for (auto r : order) sorted.push_back(rows[r]);
  for (const std::string method : {"hmm", "window"}) {
    const PredictionSet shuffled = smoothSequence(predictions(rows, "neighbour_fraction"), order, method, a, pi);
    const PredictionSet inorder = smoothSequence(predictions(sorted, "neighbour_fraction"), identity(N), method, a, pi);
    for (std::size_t k = 0; k < N; ++k) {
      EXPECT_EQ(shuffled.label[order[k]], inorder.label[k]) << method << " position " << k;
      EXPECT_EQ(std::memcmp(shuffled.scores.row(order[k]), inorder.scores.row(k), C * sizeof(float)), 0);
    }
    // reset before position 10 = the first 10 frames, then a new sequence
    std::vector<bool> reset(N, false);
    reset[10] = true;
    const PredictionSet withReset =
        smoothSequence(predictions(sorted, "neighbour_fraction"), identity(N), method, a, pi, {}, reset);
    const std::vector<std::vector<float>> tail(sorted.begin() + 10, sorted.end());
    const PredictionSet fresh = smoothSequence(predictions(tail, "neighbour_fraction"), identity(N - 10), method, a, pi);
    EXPECT_TRUE(sameRows(withReset, inorder, 10)) << method;
    bool differs = false;
    for (std::size_t k = 10; k < N; ++k) {
      EXPECT_EQ(withReset.label[k], fresh.label[k - 10]) << method << " position " << k;
      EXPECT_EQ(std::memcmp(withReset.scores.row(k), fresh.scores.row(k - 10), C * sizeof(float)), 0);
      differs |= std::memcmp(withReset.scores.row(k), inorder.scores.row(k), C * sizeof(float)) != 0;
    }
    EXPECT_TRUE(differs) << method << ": the reset changes something";
  }
}

TEST(Smooth, BadArgumentsThrow) {
  const std::vector<double> a = {0.5, 0.5, 0.5, 0.5}, pi = {0.5, 0.5};
  EXPECT_THROW(OnlineSmoother("viterbi", 2, a, pi), Error);
  EXPECT_THROW(OnlineSmoother("hmm", 2, {0.5, 0.5, 0.5}, pi), Error);
  EXPECT_THROW(OnlineSmoother("hmm", 2, {0.9, 0.5, 0.5, 0.5}, pi), Error) << "row not summing to 1";
  EXPECT_THROW(OnlineSmoother("hmm", 2, a, {1.0}), Error);
  EXPECT_THROW(OnlineSmoother("hmm", 2, a, pi, SmoothOptions{1.0, 0.5, 5}), Error) << "floor >= 1/C";
  EXPECT_THROW(OnlineSmoother("hmm", 2, a, pi, SmoothOptions{1.0, -0.1, 5}), Error);
  EXPECT_THROW(OnlineSmoother("window", 2, a, pi, SmoothOptions{1.0, 0.01, 0}), Error);
  OnlineSmoother w("window", 2, a, pi);
  const float s[2] = {1, 0};
  EXPECT_THROW(w.step(s, 2, "votes"), Error);
  OnlineSmoother h("hmm", 2, a, pi);
  EXPECT_THROW(h.step(s, 0, "decision_values"), Error);
  const PredictionSet p = predictions({{1, 0}, {0, 1}, {1, 0}}, "votes");
  EXPECT_THROW(smoothSequence(p, {0, 1}, "hmm", a, pi), Error);
  EXPECT_THROW(smoothSequence(p, {0, 1, 1}, "hmm", a, pi), Error);
  EXPECT_THROW(smoothSequence(p, {0, 1, 3}, "hmm", a, pi), Error);
  EXPECT_THROW(smoothSequence(p, {0, 1, 2}, "hmm", a, pi, {}, {true}), Error);
  EXPECT_NO_THROW(smoothSequence(p, {2, 0, 1}, "hmm", a, pi, {}, {false, true, false}));
}

// ------------------------------------------------ transition models, choosing by CV

TEST(TransitionModels, SymmetricIsTheSameBothWaysAndStayIsStayVersusMove) {
  const auto there = runs({{0, 5}, {1, 3}, {2, 4}, {0, 3}});  // 0 -> 1 -> 2 -> 0
  auto back = there;
  std::reverse(back.begin(), back.end());  // 0 -> 2 -> 1 -> 0
  EXPECT_EQ(transitionMatrix(there, 3, 0.5, "symmetric"), transitionMatrix(back, 3, 0.5, "symmetric"));
  EXPECT_NE(transitionMatrix(there, 3, 0.5, "directed"), transitionMatrix(back, 3, 0.5, "directed"));
  EXPECT_EQ(transitionMatrix(there, 3, 0.5), transitionMatrix(there, 3, 0.5, "directed")) << "directed as before";
  // stay: 14 pairs, 3 moves; Beta(2, 2): m = (3 + 2) / (14 + 4)
  const auto a = transitionMatrix(there, 3, 2.0, "stay");
  const double m = 5.0 / 18.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(a[i * 3 + j], i == j ? 1 - m : m / 2) << i << j;
  EXPECT_EQ(transitionMatrix(back, 3, 2.0, "stay"), a);
  // a held-out stretch (labels -1) breaks the chain: no pair across it
  auto held = there;
  for (int t = 4; t < 9; ++t) held[static_cast<std::size_t>(t)] = -1;  // hides the 0->1 and 1->2 moves
  const auto b = transitionMatrix(held, 3, 0.0, "stay");
  EXPECT_DOUBLE_EQ(b[0], 1 - 1.0 / 8.0) << "8 pairs left, one move (2 -> 0)";
  EXPECT_THROW(transitionMatrix(there, 3, 1.0, "sideways"), Error);
  EXPECT_EQ(transitionMatrix({}, 1, 0.0, "stay"), std::vector<double>{1.0});
}

TEST(TransitionModels, LikelihoodEmissionsDivideByTheClassFrequencies) {
  const std::vector<double> a = {0.5, 0.5, 0.5, 0.5}, pi = {0.8, 0.2};
  const float s[2] = {0.6f, 0.4f};
  SmoothOptions post, like;
  post.floor = like.floor = 0.0;
  like.emission = "likelihood";
  OnlineSmoother p("hmm", 2, a, pi, post), l("hmm", 2, a, pi, like);
  p.step(s, 0, "calibrated");
  l.step(s, 0, "calibrated");
  // frame 1: prediction (0.5, 0.5); posterior (0.6, 0.4) -> 0; likelihood (0.6/0.8, 0.4/0.2) -> 1
  EXPECT_EQ(p.step(s, 0, "calibrated").label, 0);
  const SmoothStep st = l.step(s, 0, "calibrated");
  EXPECT_EQ(st.label, 1);
  EXPECT_NEAR(st.scores[1], 2.0 / 2.75, 1e-6);
  like.emission = "odds";
  EXPECT_THROW(OnlineSmoother("hmm", 2, a, pi, like), Error);
}

namespace {

/// A model info with out-of-fold calibrated scores: a walk of 3 rooms, scores
/// noisy towards the truth, raw labels their argmax, 4 blocks.
ModelInfo infoWithCv(std::uint32_t seed) {
  ModelInfo m;
  m.classes.code = {"A", "B", "C"};
  m.classes.name = m.classes.code;
  m.train_labels = runs({{0, 9}, {1, 7}, {2, 8}, {0, 6}, {1, 5}, {2, 7}, {0, 6}, {1, 8}});
  const std::size_t n = m.train_labels.size();
  Calibration cal;
  cal.folds = 4;
  for (std::size_t i = 0; i < n; ++i) cal.cv_fold.push_back(static_cast<std::int32_t>(i * 4 / n));
  std::mt19937 rng(seed);
  std::vector<std::vector<float>> rows;
  for (std::size_t i = 0; i < n; ++i) {
    auto r = randomRow(rng, 3, "calibrated");
    r[static_cast<std::size_t>(m.train_labels[i])] += 0.35f;
    float sum = r[0] + r[1] + r[2];
    for (auto& v : r) v /= sum;
    rows.push_back(r);
  }
  cal.cv = predictions(rows, "calibrated");
  m.train_ids.assign(n, "f");
  m.calibration = cal;
  return m;
}

}  // namespace

TEST(ChooseSmoothing, EachBlockIsFilteredWithTheLabelsOutsideItAndTheBestCandidateWins) {
  const ModelInfo info = infoWithCv(4);
  const SmoothGrid grid;  // defaults
  const SmoothChoice c = chooseSmoothing("hmm", info, grid);
  ASSERT_TRUE(c.tuned);
  const Json& rows = c.cv.at("grid");
  ASSERT_EQ(rows.size(), 2u * 2u * 6u * 4u);
  // recompute one candidate by hand: block f filtered afresh, its chain and class frequencies from outside f
  SmoothOptions o;
  o.emission = "likelihood";
  o.transition = "symmetric";
  o.prior = 1;
  o.floor = 0.01;
  const auto& cal = *info.calibration;
  std::vector<std::int32_t> smoothed(info.train_labels.size());
  for (int f = 0; f < 4; ++f) {
    auto outside = info.train_labels;
    for (std::size_t i = 0; i < outside.size(); ++i)
      if (cal.cv_fold[i] == f) outside[i] = -1;
    OnlineSmoother s("hmm", 3, transitionMatrix(outside, 3, 1, "symmetric"), initialDistribution(outside, 3, 1), o);
    for (std::size_t i = 0; i < outside.size(); ++i)
      if (cal.cv_fold[i] == f) smoothed[i] = s.step(cal.cv.scores.row(i), cal.cv.label[i], "calibrated").label;
  }
  const Metrics m = computeMetrics(info.train_labels, smoothed, 3);
  bool found = false;
  for (const auto& r : rows)
    if (r.at("emission") == "likelihood" && r.at("transition") == "symmetric" && r.at("prior") == 1.0 &&
        r.at("floor") == 0.01) {
      found = true;
      EXPECT_DOUBLE_EQ(r.at("balanced_accuracy").get<double>(), *m.balanced_accuracy);
      EXPECT_DOUBLE_EQ(r.at("accuracy").get<double>(), m.accuracy);
    }
  EXPECT_TRUE(found);
  // the winner: highest balanced accuracy, then accuracy, then grid order
  std::size_t best = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double b = rows[k].at("balanced_accuracy"), bb = rows[best].at("balanced_accuracy");
    if (b > bb || (b == bb && rows[k].at("accuracy").get<double>() > rows[best].at("accuracy").get<double>())) best = k;
  }
  EXPECT_EQ(c.cv.at("chosen"), rows[best]);
  EXPECT_EQ(c.options.transition, rows[best].at("transition"));
  EXPECT_EQ(c.options.emission, rows[best].at("emission"));
  EXPECT_EQ(c.options.prior, rows[best].at("prior").get<double>());
  EXPECT_EQ(c.transition, transitionMatrix(info.train_labels, 3, c.options.prior, c.options.transition))
      << "the chosen chain is learnt from the whole training walk";
  const Metrics raw = computeMetrics(info.train_labels, cal.cv.label, 3);
  EXPECT_DOUBLE_EQ(c.cv.at("raw").at("balanced_accuracy").get<double>(), *raw.balanced_accuracy);
  EXPECT_GT(c.cv.at("chosen").at("balanced_accuracy").get<double>(), *raw.balanced_accuracy)
      << "on a walk of long visits the filter must help out of fold";
  // the window: window 1 is the raw labels themselves
  const SmoothChoice w = chooseSmoothing("window", info, grid);
  EXPECT_EQ(w.cv.at("grid")[0].at("balanced_accuracy"), c.cv.at("raw").at("balanced_accuracy"));
  EXPECT_GE(w.cv.at("chosen").at("balanced_accuracy").get<double>(), *raw.balanced_accuracy);
}

TEST(ChooseSmoothing, OneCandidateNeedsNoOutOfFoldScoresSeveralDo) {
  ModelInfo info = infoWithCv(2);
  info.calibration.reset();
  EXPECT_THROW(chooseSmoothing("hmm", info, SmoothGrid{}), Error);
  SmoothGrid one;
  one.emission = {"posterior"};
  one.transition = {"directed"};
  one.prior = {0.5};
  one.floor = {0.02};
  const SmoothChoice c = chooseSmoothing("hmm", info, one);
  EXPECT_FALSE(c.tuned);
  EXPECT_TRUE(c.cv.is_null());
  EXPECT_EQ(c.transition, transitionMatrix(info.train_labels, 3, 0.5, "directed"));
  one.floor = {0.4};  // >= 1/3: nothing left
  EXPECT_THROW(chooseSmoothing("hmm", infoWithCv(2), one), Error);
  EXPECT_THROW(parseNumberList("1,,2", "--prior", false), Error);
  EXPECT_THROW(parseNumberList("nan", "--prior", false), Error);
  EXPECT_THROW(parseNumberList("0.5,1", "--floor", true), Error);
  EXPECT_EQ(parseNumberList("0.5, 1e2", "--prior", false), (std::vector<double>{0.5, 100}));
  EXPECT_THROW(parseWindowList("03", "--window"), Error);
  EXPECT_EQ(parseWindowList("1,3", "--window"), (std::vector<int>{1, 3}));
  EXPECT_THROW(parseTransitionList("stay,up", "--transition"), Error);
}

TEST(ChooseSmoothing, AFilterNoBetterThanTheRawLabelsOutOfFoldIsNotApplied) {
  ModelInfo info = infoWithCv(4);
  info.calibration->cv.label = info.train_labels;  // raw out-of-fold labels already perfect
  const SmoothChoice c = chooseSmoothing("hmm", info, SmoothGrid{});
  EXPECT_TRUE(c.passthrough);
  EXPECT_EQ(c.filterMethod(), "none");
  EXPECT_EQ(c.cv.at("chosen").at("raw"), true);
  EXPECT_EQ(c.cv.at("chosen").at("balanced_accuracy"), 1.0);
  EXPECT_TRUE(c.cv.at("best_filter").contains("emission"));
  // the smoother then passes the raw labels and scores through
  OnlineSmoother s = makeSmoother(c, 3);
  const float scores[3] = {0.2f, 0.5f, 0.3f};
  const SmoothStep st = s.step(scores, 2, "calibrated");
  EXPECT_EQ(st.label, 2);
  EXPECT_EQ(st.scores[1], 0.5f);
  // one candidate fixed by hand is applied as given
  SmoothGrid one;
  one.emission = {"posterior"};
  one.transition = {"stay"};
  one.prior = {1};
  one.floor = {0.01};
  EXPECT_FALSE(chooseSmoothing("hmm", info, one).passthrough);
  // the window has the raw labels as window 1
  EXPECT_EQ(chooseSmoothing("window", info, SmoothGrid{}).options.window, 1);
}
