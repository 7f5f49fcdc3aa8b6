// The linear classifier (liblinear): against scikit-learn's LinearSVC (which
// wraps liblinear too), its decisions and labels, determinism (threads, runs,
// concurrent fits), the model round trip and the refusals.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <sstream>
#include <thread>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/plugins.hpp"
#include "semloc/registry.hpp"
#include "sklearn_reference.hpp"
#include "test_support.hpp"
#include "toy_histograms.hpp"

using namespace semloc;
using semloc::test::errorOf;
using semloc::test::Toy;

namespace {

std::unique_ptr<Classifier> makeLinear(const std::vector<std::string>& overrides) {
  const auto& info = ClassifierRegistry::instance().get("linear");
  return info.make(resolveParams(info.params, overrides, "classifier linear"));
}

std::string num(const std::string& name, double v) {
  std::ostringstream s;
  s.precision(17);
  s << name << "=" << v;
  return s.str();
}

/// Signed, L2-normalized rows like VLAD's: class c around a random direction
/// mu_c, plus Gaussian noise of `spread`; classes interleaved (row i: class i % C).
Toy signedData(int n_classes, int per_class, std::size_t dim, double spread, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<std::vector<double>> mu(static_cast<std::size_t>(n_classes), std::vector<double>(dim));
  std::mt19937 mrng(1234);  // the same class directions for every seed: train and test sets agree
  for (auto& m : mu)
    for (auto& v : m) v = g(mrng);
  Toy t;
  t.x.cols = dim;
  for (int i = 0; i < per_class; ++i)
    for (int c = 0; c < n_classes; ++c) {
      std::vector<double> r(dim);
      double n2 = 0.0;
      for (std::size_t d = 0; d < dim; ++d) {
        r[d] = mu[static_cast<std::size_t>(c)][d] + spread * g(rng);
        n2 += r[d] * r[d];
      }
      for (double v : r) t.x.data.push_back(static_cast<float>(v / std::sqrt(n2)));
      t.y.push_back(c);
      ++t.x.rows;
    }
  return t;
}

double accuracy(const std::vector<std::int32_t>& a, const std::vector<std::int32_t>& b) {
  std::size_t c = 0;
  for (std::size_t i = 0; i < a.size(); ++i) c += a[i] == b[i];
  return static_cast<double>(c) / static_cast<double>(a.size());
}

/// c's /model saved into a file, then read back by `look`.
void withSavedModel(const Classifier& c, const std::string& path, const std::function<void(const H5Group&)>& look) {
  {
    H5Writer w(path);
    auto g = w.root().group("model");
    c.save(g);
    w.commit();
  }
  H5Reader r(path);
  look(r.root().openGroup("model"));
}

std::vector<float> savedWeights(const Classifier& c) {
  semloc::test::TempDir dir("linear-w");
  std::vector<float> w;
  withSavedModel(c, dir / "m.h5", [&](const H5Group& g) { g.read("weights", w); });
  return w;
}

void agreeWithLinearSvc(int n_classes, double C, const std::string& class_weight) {
  if (!semloc::test::haveSklearn()) GTEST_SKIP() << "no python3 with numpy and scikit-learn";
  const std::size_t dim = 30;
  Toy train = signedData(n_classes, 30, dim, 1.6, 61), test = signedData(n_classes, 25, dim, 1.6, 62);
  if (class_weight == "balanced") {  // unequal classes: keep only 10 rows of class 0
    Toy kept;
    kept.x.cols = dim;
    int zeros = 0;
    for (std::size_t i = 0; i < train.x.rows; ++i) {
      if (train.y[i] == 0 && ++zeros > 10) continue;
      kept.x.data.insert(kept.x.data.end(), train.x.row(i), train.x.row(i) + dim);
      kept.y.push_back(train.y[i]);
      ++kept.x.rows;
    }
    train = kept;
  }
  const double eps = 1e-5;
  auto lin = makeLinear({"cv_folds=0", num("C", C), num("eps", eps), "class_weight=" + class_weight});
  lin->fit(train.x, train.y, n_classes);
  EXPECT_FALSE(lin->fitInfo().contains("liblinear_messages")) << lin->fitInfo().dump();
  const auto ours = lin->predict(test.x);
  ASSERT_EQ(ours.score_kind, "decision");
  Json params = {{"C", C}, {"eps", eps}};
  if (class_weight == "balanced") params["class_weight"] = "balanced";
  const Json ref = semloc::test::sklearnReference("linear_svc", train.x, train.y, test.x, params);

  // weights: ours in liblinear's label order (first appearance: 0, 1, ... here), sklearn's by class
  const auto w = savedWeights(*lin);
  ASSERT_EQ(w.size(), static_cast<std::size_t>(n_classes) * (dim + 1));
  double worst_w = 0.0, scale = 0.0;
  for (int c = 0; c < n_classes; ++c)
    for (std::size_t d = 0; d <= dim; ++d) {
      const double theirs = ref["weights"][c][d].get<double>();
      worst_w = std::max(worst_w, std::abs(w[c * (dim + 1) + d] - theirs));
      scale = std::max(scale, std::abs(theirs));
    }
  double worst_d = 0.0;
  for (std::size_t r = 0; r < test.x.rows; ++r)
    for (int c = 0; c < n_classes; ++c)
      worst_d = std::max(worst_d, std::abs(ours.scores.row(r)[c] - ref["decision"][r][c].get<double>()));
  const double acc = accuracy(ours.label, test.y);
  std::cout << n_classes << " classes, C=" << C << " " << class_weight << ": largest |w - LinearSVC's| " << worst_w
            << " (largest |w| " << scale << "), largest |decision - LinearSVC's| " << worst_d << ", accuracy "
            << acc << "\n";
  EXPECT_LT(worst_w, 1e-4 * scale);
  EXPECT_LT(worst_d, 1e-4);
  EXPECT_EQ(Json(ours.label), ref["pred"]);
  EXPECT_LT(acc, 1.0) << "data should overlap";
  EXPECT_GT(acc, 1.0 / n_classes + 0.1);
}

}  // namespace

TEST(Linear, AgreesWithLinearSvcTwoClasses) { agreeWithLinearSvc(2, 1.0, "none"); }
TEST(Linear, AgreesWithLinearSvcThreeClassesOneVsRest) { agreeWithLinearSvc(3, 0.1, "none"); }
TEST(Linear, AgreesWithLinearSvcFourClasses) { agreeWithLinearSvc(4, 10.0, "none"); }
TEST(Linear, AgreesWithLinearSvcFourClassesBalanced) { agreeWithLinearSvc(4, 1.0, "balanced"); }

TEST(Linear, DecisionsAreTheWeightsTimesTheRowsAndTheLabelTheirArgmax) {
  const Toy train = signedData(3, 20, 16, 1.0, 71), test = signedData(3, 10, 16, 1.0, 72);
  auto lin = makeLinear({"cv_folds=0"});
  lin->fit(train.x, train.y, 3);
  const auto p = lin->predict(test.x);
  const auto w = savedWeights(*lin);
  ASSERT_EQ(w.size(), 3u * 17u);
  semloc::test::TempDir dir("linear-ci");
  std::vector<std::int32_t> ci;
  withSavedModel(*lin, dir / "m.h5", [&](const H5Group& g) { g.read("class_index", ci); });
  ASSERT_EQ(ci, (std::vector<std::int32_t>{0, 1, 2}));
  for (std::size_t r = 0; r < test.x.rows; ++r) {
    int best = 0;
    for (int c = 0; c < 3; ++c) {
      double d = w[c * 17 + 16];
      for (std::size_t k = 0; k < 16; ++k) d += double(w[c * 17 + k]) * test.x.row(r)[k];
      EXPECT_NEAR(p.scores.row(r)[c], d, 1e-5) << r << "," << c;
      if (p.scores.row(r)[c] > p.scores.row(r)[best]) best = c;
    }
    EXPECT_EQ(p.label[r], best) << r;
  }
  EXPECT_GT(accuracy(p.label, test.y), 0.9);
  // bias=0: no intercept column weight
  auto nob = makeLinear({"cv_folds=0", "bias=0"});
  nob->fit(train.x, train.y, 3);
  const auto wb = savedWeights(*nob);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(wb[c * 17 + 16], 0.0f);
}

TEST(Linear, TwoClassesAreOneProblemWithOppositeWeights) {
  const Toy t = signedData(2, 20, 12, 1.2, 73);
  auto lin = makeLinear({"cv_folds=0"});
  lin->fit(t.x, t.y, 2);
  const auto w = savedWeights(*lin);
  ASSERT_EQ(w.size(), 2u * 13u);
  for (std::size_t k = 0; k < 13; ++k) EXPECT_EQ(w[k], -w[13 + k]) << k;
  const auto p = lin->predict(t.x);
  for (std::size_t r = 0; r < t.x.rows; ++r) EXPECT_EQ(p.scores.row(r)[0], -p.scores.row(r)[1]);
}

TEST(Linear, ClassesMissingFromTrainingScoreZeroAndAreNeverPredicted) {
  const Toy t = signedData(4, 10, 12, 0.8, 74);
  Matrix x;
  x.cols = t.x.cols;
  std::vector<std::int32_t> y;
  for (std::size_t i = 0; i < t.x.rows; ++i)
    if (t.y[i] != 2) {
      x.data.insert(x.data.end(), t.x.row(i), t.x.row(i) + x.cols);
      y.push_back(t.y[i]);
      ++x.rows;
    }
  auto lin = makeLinear({"cv_folds=0"});
  lin->fit(x, y, 4);
  EXPECT_EQ(lin->fitInfo()["n_labels"], 3);
  const auto p = lin->predict(t.x);
  ASSERT_EQ(p.scores.cols, 4u);
  for (std::size_t r = 0; r < p.scores.rows; ++r) {
    EXPECT_EQ(p.scores.row(r)[2], 0.0f);
    EXPECT_NE(p.label[r], 2);
  }
}

TEST(Linear, SearchesCByContiguousBlocks) {
  const Toy train = signedData(3, 20, 16, 1.8, 75), test = signedData(3, 10, 16, 1.8, 76);
  auto lin = makeLinear({"cv_folds=4"});
  lin->fit(train.x, train.y, 3);
  const Json info = lin->fitInfo();
  EXPECT_EQ(info["cv"]["split"], "blocks");
  EXPECT_EQ(info["cv"]["folds"], 4);
  ASSERT_EQ(info["cv"]["grid"].size(), 5u);
  double best = -1.0, best_c = 0.0;
  for (const auto& g : info["cv"]["grid"]) {
    EXPECT_EQ(g.size(), 2u) << g.dump();
    if (g["accuracy"].get<double>() > best) {
      best = g["accuracy"].get<double>();
      best_c = g["C"].get<double>();
    }
  }
  EXPECT_EQ(info["cv_accuracy"].get<double>(), best);
  EXPECT_EQ(info["C"].get<double>(), best_c);
  EXPECT_EQ(info["solver"], "l2r_l2loss_svc_dual");
  EXPECT_EQ(info["eps"].get<double>(), 0.1);  // liblinear's default for -s 1
  EXPECT_EQ(lin->tunedParams(), Json({{"C", best_c}, {"cv_folds", 0}}));
  // the tuned C without a search: the same model
  auto again = makeLinear({"cv_folds=0", num("C", best_c)});
  again->fit(train.x, train.y, 3);
  EXPECT_EQ(again->predict(test.x).scores.data, lin->predict(test.x).scores.data);
  // a walk whose first block is one class: that block's training part lacks it, the first part is
  // predicted, not refused
  const Toy first = semloc::test::classFirst(signedData(3, 10, 16, 0.5, 77), 2);
  auto runs = makeLinear({"cv_folds=3"});
  ASSERT_NO_THROW(runs->fit(first.x, first.y, 3));
  EXPECT_LE(runs->fitInfo()["cv_accuracy"].get<double>(), 2.0 / 3.0 + 1e-12);
  auto random = makeLinear({"cv_folds=3", "cv_split=random"});
  random->fit(first.x, first.y, 3);
  EXPECT_EQ(random->fitInfo()["cv"]["split"], "random");
}

TEST(Linear, EverySolverLearnsSeparableData) {
  const Toy train = signedData(3, 15, 20, 0.3, 78), test = signedData(3, 10, 20, 0.3, 79);
  for (const char* s : {"l2r_l2loss_svc_dual", "l2r_l2loss_svc", "l2r_l1loss_svc_dual", "mcsvm_cs", "l2r_lr",
                        "l2r_lr_dual", "l1r_l2loss_svc", "l1r_lr"}) {
    auto lin = makeLinear({std::string("solver=") + s, "cv_folds=0", "C=10"});
    lin->fit(train.x, train.y, 3);
    EXPECT_EQ(lin->predict(test.x).label, test.y) << s;
    EXPECT_EQ(lin->fitInfo()["solver"], s);
  }
}

// liblinear's coordinate descent draws its row order from rand(): seeded
// before every fit, under one lock, so thread counts and concurrent fits do
// not change a bit; the seed does.
TEST(Linear, IdenticalWithOneAndTwoThreadsRunToRunAndConcurrently) {
  const Toy train = signedData(4, 20, 40, 1.5, 81), test = signedData(4, 10, 40, 1.5, 82);
  const std::vector<std::string> params = {"cv_folds=4", "cv_split=random", "seed=3"};
  PredictionSet p[2];
  Json info[2];
  std::vector<float> w[2];
  for (int t : {0, 1}) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, t + 1);
    auto lin = makeLinear(params);
    lin->fit(train.x, train.y, 4);
    p[t] = lin->predict(test.x);
    info[t] = lin->fitInfo();
    w[t] = savedWeights(*lin);
  }
  EXPECT_EQ(p[0].label, p[1].label);
  EXPECT_EQ(p[0].scores.data, p[1].scores.data);
  EXPECT_EQ(info[0].dump(), info[1].dump());
  EXPECT_EQ(w[0], w[1]);
  // four fits at once on four threads (rand() is one process-wide state): each as alone
  std::vector<std::vector<float>> concurrent(4);
  {
    std::vector<std::thread> threads;
    for (int k = 0; k < 4; ++k)
      threads.emplace_back([&, k] {
        auto lin = makeLinear(params);
        lin->fit(train.x, train.y, 4);
        concurrent[static_cast<std::size_t>(k)] = savedWeights(*lin);
      });
    for (auto& t : threads) t.join();
  }
  for (const auto& c : concurrent) EXPECT_EQ(c, w[0]);
  // another seed: another row order of the dual solver, other weights (at eps 0.1, in their last bits at least)
  auto other = makeLinear({"cv_folds=0", "seed=4"});
  other->fit(train.x, train.y, 4);
  auto same = makeLinear({"cv_folds=0", "seed=3"});
  same->fit(train.x, train.y, 4);
  auto same2 = makeLinear({"cv_folds=0", "seed=3"});
  same2->fit(train.x, train.y, 4);
  EXPECT_EQ(savedWeights(*same), savedWeights(*same2));
  EXPECT_NE(savedWeights(*other), savedWeights(*same));
}

TEST(Linear, ModelRoundTripAndLoadChecks) {
  semloc::test::TempDir dir("linear-model");
  const Toy train = signedData(3, 15, 10, 1.0, 83), test = signedData(3, 10, 10, 1.0, 84);
  auto lin = makeLinear({"cv_folds=0", "solver=l2r_lr"});
  lin->fit(train.x, train.y, 3);
  const auto p = lin->predict(test.x);
  withSavedModel(*lin, dir / "m.h5", [&](const H5Group& g) {
    EXPECT_EQ(g.dims("weights"), (std::vector<hsize_t>{3, 11}));
    EXPECT_EQ(g.attrString("solver"), "l2r_lr");
    EXPECT_EQ(g.attrDouble("bias"), 1.0);
    EXPECT_EQ(g.attrDouble("eps"), 0.01);
    EXPECT_EQ(g.attrInt("dim"), 10);
    EXPECT_EQ(g.attrInt("n_classes"), 3);
    auto back = makeLinear({"solver=l2r_lr"});
    back->load(g);
    const auto q = back->predict(test.x);
    EXPECT_EQ(q.label, p.label);
    EXPECT_EQ(q.scores.data, p.scores.data);
    std::string m = errorOf([&] { makeLinear({})->load(g); });
    EXPECT_NE(m.find("m.h5"), std::string::npos) << m;
    EXPECT_NE(m.find("'l2r_lr' does not match the classifier parameter solver 'l2r_l2loss_svc_dual'"),
              std::string::npos)
        << m;
    m = errorOf([&] { makeLinear({"solver=l2r_lr", "bias=2"})->load(g); });
    EXPECT_NE(m.find("bias"), std::string::npos) << m;
  });
  // damaged models: a label outside the classes, a repeated label, a wrong shape, a NaN weight
  auto damaged = [&](const std::string& name, const std::vector<std::int32_t>& ci, std::vector<hsize_t> shape,
                     float first) -> std::string {
    const std::string path = dir / name;
    {
      H5Writer w(path);
      auto g = w.root().group("model");
      std::vector<float> weights(shape[0] * shape[1], 0.5f);
      weights[0] = first;
      g.write("weights", weights, shape);
      g.write("class_index", ci);
      g.attr("solver", "l2r_l2loss_svc_dual");
      g.attr("C", 1.0);
      g.attr("bias", 1.0);
      g.attr("eps", 0.1);
      g.attr("dim", std::int64_t{4});
      g.attr("n_classes", std::int64_t{3});
      w.commit();
    }
    return path;
  };
  auto loadError = [&](const std::string& path) {
    H5Reader r(path);
    return errorOf([&] { makeLinear({})->load(r.root().openGroup("model")); });
  };
  EXPECT_NE(loadError(damaged("a.h5", {0, 3}, {2, 5}, 0.5f)).find("a label outside [0, n_classes)"),
            std::string::npos);
  EXPECT_NE(loadError(damaged("b.h5", {1, 1}, {2, 5}, 0.5f)).find("a label repeated"), std::string::npos);
  EXPECT_NE(loadError(damaged("c.h5", {0, 1}, {2, 4}, 0.5f)).find("shape is not [n_labels, dim + 1]"),
            std::string::npos);
  EXPECT_NE(loadError(damaged("d.h5", {0, 1}, {2, 5}, NAN)).find("a value is not finite"), std::string::npos);
  {  // a well-formed one loads and predicts
    H5Reader r(damaged("e.h5", {0, 2}, {2, 5}, 0.5f));
    auto ok = makeLinear({});
    EXPECT_NO_THROW(ok->load(r.root().openGroup("model")));
  }
}

TEST(Linear, RefusesBadParametersAndInputs) {
  std::string m = errorOf([] { makeLinear({"solver=svc"}); });
  EXPECT_NE(m.find("classifier linear: solver 'svc' is not one of l2r_l2loss_svc_dual, l2r_l2loss_svc, "
                   "l2r_l1loss_svc_dual, mcsvm_cs, l2r_lr, l2r_lr_dual, l1r_l2loss_svc, l1r_lr"),
            std::string::npos)
      << m;
  EXPECT_NE(errorOf([] { makeLinear({"C=0"}); }).find("C must be > 0"), std::string::npos);
  EXPECT_NE(errorOf([] { makeLinear({"bias=-1"}); }).find("bias must be >= 0"), std::string::npos);
  EXPECT_NE(errorOf([] { makeLinear({"eps=-0.1"}); }).find("eps must be >= 0"), std::string::npos);
  EXPECT_NE(errorOf([] { makeLinear({"cv_folds=1"}); }).find("cv_folds must be 0"), std::string::npos);
  EXPECT_NE(errorOf([] { makeLinear({"cv_split=strat"}); }).find("cv_split 'strat' is not one of blocks, random"),
            std::string::npos);
  EXPECT_NE(errorOf([] { makeLinear({"class_weight=auto"}); }).find("class_weight 'auto'"), std::string::npos);
  EXPECT_NE(errorOf([] { makeLinear({"c_grid=1,-2"}); }).find("classifier linear: c_grid: '-2' is not a positive"),
            std::string::npos);

  Toy t = signedData(2, 5, 6, 1.0, 85);
  auto lin = makeLinear({"cv_folds=0"});
  std::vector<std::int32_t> one(t.y.size(), 1);
  m = errorOf([&] { lin->fit(t.x, one, 2); });
  EXPECT_NE(m.find("only one class"), std::string::npos) << m;
  std::vector<std::int32_t> out = t.y;
  out[3] = 2;
  m = errorOf([&] { lin->fit(t.x, out, 2); });
  EXPECT_NE(m.find("row 3 has label 2 outside [0, 2)"), std::string::npos) << m;
  Toy bad = t;
  bad.x.data[6 * 4 + 1] = NAN;
  m = errorOf([&] { lin->fit(bad.x, bad.y, 2); });
  EXPECT_NE(m.find("classifier linear: row 4 has a non-finite value"), std::string::npos) << m;
  m = errorOf([&] { lin->predict(t.x); });
  EXPECT_NE(m.find("predict before fit"), std::string::npos) << m;
  lin->fit(t.x, t.y, 2);
  m = errorOf([&] { lin->predict(bad.x); });
  EXPECT_NE(m.find("row 4 has a non-finite value"), std::string::npos) << m;
  Matrix wrong;
  wrong.rows = 1;
  wrong.cols = 7;
  wrong.data.assign(7, 0.1f);
  m = errorOf([&] { lin->predict(wrong); });
  EXPECT_NE(m.find("rows of dimension 7, the model has dimension 6"), std::string::npos) << m;
  // signed values are what it is for: no refusal of negatives
  EXPECT_LT(*std::min_element(t.x.data.begin(), t.x.data.end()), 0.0f);
}
