#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/kernels.hpp"
#include "semloc/plugins.hpp"
#include "semloc/registry.hpp"
#include "sklearn_reference.hpp"
#include "test_support.hpp"
#include "toy_histograms.hpp"

using namespace semloc;
using semloc::test::Toy;
using semloc::test::classFirst;
using semloc::test::toyData;

static std::unique_ptr<Classifier> makeSvm(const std::vector<std::string>& overrides) {
  const auto& info = ClassifierRegistry::instance().get("svm");
  return info.make(resolveParams(info.params, overrides, "classifier svm"));
}

static double accuracy(const std::vector<std::int32_t>& a, const std::vector<std::int32_t>& b) {
  std::size_t c = 0;
  for (std::size_t i = 0; i < a.size(); ++i) c += a[i] == b[i];
  return static_cast<double>(c) / static_cast<double>(a.size());
}

TEST(Svm, SeparableToyDataIsLearnedPerfectly) {
  auto train = toyData(3, 20, 8, 0.0, 1), test = toyData(3, 15, 8, 0.0, 2);
  auto svm = makeSvm({});  // default: 5-fold CV over the grid
  svm->fit(train.x, train.y, 3);
  auto p = svm->predict(train.x);
  EXPECT_EQ(p.label, train.y);
  auto q = svm->predict(test.x);
  EXPECT_EQ(q.label, test.y);
  EXPECT_EQ(q.score_kind, "decision");
  ASSERT_EQ(q.scores.cols, 3u);
  for (std::size_t r = 0; r < q.scores.rows; ++r) {
    float sum = 0;
    for (std::size_t c = 0; c < 3; ++c) sum += q.scores.row(r)[c];
    EXPECT_NEAR(sum, 0.0f, 1e-5);  // each pair's value counts + for one class, - for the other
    // separable data: the vote winner wins every pair, so its mean decision value is the largest and positive
    const float* s = q.scores.row(r);
    EXPECT_GT(s[q.label[r]], 0.0f);
    for (std::size_t c = 0; c < 3; ++c)
      if (static_cast<std::int32_t>(c) != q.label[r]) EXPECT_LT(s[c], s[q.label[r]]);
  }
  const Json info = svm->fitInfo();
  ASSERT_TRUE(info.contains("cv"));
  EXPECT_EQ(info["cv"]["grid"].size(), 25u);
  EXPECT_EQ(info["cv_accuracy"].get<double>(), 1.0);
  // the chosen point has the best CV accuracy, and C / gamma follow from it
  double best = 0;
  for (const auto& g : info["cv"]["grid"]) best = std::max(best, g["accuracy"].get<double>());
  EXPECT_EQ(info["cv_accuracy"].get<double>(), best);
  EXPECT_DOUBLE_EQ(info["gamma"].get<double>(),
                   info["gamma_scale"].get<double>() / info["mean_chi2"].get<double>());
}

TEST(Svm, ClassesMissingFromTrainingGetNoVotes) {
  // 4 classes declared, class 1 absent from training
  auto t = toyData(4, 10, 8, 0.0, 5);
  Matrix x;
  x.cols = t.x.cols;
  std::vector<std::int32_t> y;
  for (std::size_t i = 0; i < t.x.rows; ++i)
    if (t.y[i] != 1) {
      x.data.insert(x.data.end(), t.x.row(i), t.x.row(i) + x.cols);
      y.push_back(t.y[i]);
      ++x.rows;
    }
  auto svm = makeSvm({"cv_folds=0"});
  svm->fit(x, y, 4);
  auto p = svm->predict(t.x);
  ASSERT_EQ(p.scores.cols, 4u);
  for (std::size_t r = 0; r < p.scores.rows; ++r) {
    EXPECT_EQ(p.scores.row(r)[1], 0.0f);
    EXPECT_NE(p.label[r], 1);
  }
}

TEST(Svm, RejectsBadInput) {
  auto t = toyData(2, 5, 4, 0.0, 1);
  EXPECT_THROW(makeSvm({"class_weight=some"}), Error);
  EXPECT_THROW(makeSvm({"c_grid=1,x"}), Error);
  EXPECT_THROW(makeSvm({"cv_folds=1"}), Error);
  EXPECT_THROW(makeSvm({"cv_split=Blocks"}), Error);
  EXPECT_THROW(makeSvm({"cv_split="}), Error);
  try {
    makeSvm({"cv_split=stratified"});
    ADD_FAILURE() << "no error for cv_split=stratified";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("classifier svm: cv_split 'stratified' is not one of blocks, random"), std::string::npos) << m;
  }
  EXPECT_THROW(makeSvm({"C=0"}), Error);
  auto svm = makeSvm({"cv_folds=0"});
  std::vector<std::int32_t> one(t.y.size(), 0);
  EXPECT_THROW(svm->fit(t.x, one, 2), Error);  // one class only
  auto neg = t;
  neg.x.data[3] = -0.1f;
  EXPECT_THROW(svm->fit(neg.x, neg.y, 2), Error);
  svm->fit(t.x, t.y, 2);
  Matrix wrong;
  wrong.rows = 1;
  wrong.cols = 5;
  wrong.data.assign(5, 0.2f);
  EXPECT_THROW(svm->predict(wrong), Error);
}

// Write a precomputed kernel in libsvm's text format: "label 0:i 1:K(i,1) ..."
static void writeKernelFile(const std::string& path, const Matrix& rows, const std::vector<std::int32_t>& y,
                            const Matrix& train, double gamma, bool training) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  for (std::size_t i = 0; i < rows.rows; ++i) {
    std::fprintf(f, "%d 0:%zu", y[i], training ? i + 1 : std::size_t{0});
    for (std::size_t j = 0; j < train.rows; ++j)
      std::fprintf(f, " %zu:%.17g", j + 1,
                   expChi2FromDistance(chi2Distance(rows.row(i), train.row(j), train.cols), gamma));
    std::fprintf(f, "\n");
  }
  std::fclose(f);
}

static std::vector<std::int32_t> readLabels(const std::string& path, std::vector<std::vector<double>>* probs) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::int32_t> out;
  while (std::getline(in, line)) {
    if (line.rfind("labels", 0) == 0) continue;
    std::istringstream s(line);
    double l;
    s >> l;
    out.push_back(static_cast<std::int32_t>(l));
    if (probs) {
      std::vector<double> p;
      double v;
      while (s >> v) p.push_back(v);
      probs->push_back(p);
    }
  }
  return out;
}

static void agreeWithLibsvmTools(int n_classes, double C, double gamma_scale, const std::string& class_weight,
                                 bool probability) {
  semloc::test::TempDir dir("svm-agree");
  auto train = toyData(n_classes, 30, 10, 0.75, 11), test = toyData(n_classes, 25, 10, 0.75, 12);
  std::vector<double> weights;
  if (class_weight == "balanced") {  // unequal classes: keep only 10 rows of class 0
    Toy kept;
    kept.x.cols = train.x.cols;
    int zeros = 0;
    for (std::size_t i = 0; i < train.x.rows; ++i) {
      if (train.y[i] == 0 && ++zeros > 10) continue;
      kept.x.data.insert(kept.x.data.end(), train.x.row(i), train.x.row(i) + train.x.cols);
      kept.y.push_back(train.y[i]);
      ++kept.x.rows;
    }
    train = kept;
    for (int k = 0; k < n_classes; ++k)
      weights.push_back(static_cast<double>(train.x.rows) / (n_classes * (k == 0 ? 10.0 : 30.0)));
  }
  std::ostringstream c;
  c << "C=" << C;
  std::ostringstream g;
  g << "gamma_scale=" << gamma_scale;
  auto svm = makeSvm({"cv_folds=0", c.str(), g.str(), "class_weight=" + class_weight,
                      std::string("probability=") + (probability ? "true" : "false")});
  svm->fit(train.x, train.y, n_classes);
  const auto ours = svm->predict(test.x);

  const double gamma = gamma_scale / meanPairDistance(selfDistances(train.x, Distance::Chi2), train.x.rows);
  ASSERT_DOUBLE_EQ(svm->fitInfo()["gamma"].get<double>(), gamma);
  writeKernelFile(dir / "train.txt", train.x, train.y, train.x, gamma, true);
  writeKernelFile(dir / "test.txt", test.x, test.y, train.x, gamma, false);
  std::ostringstream cmd;
  cmd.precision(17);
  cmd << "/usr/bin/svm-train -q -s 0 -t 4 -c " << C << (probability ? " -b 1" : "");
  if (class_weight == "balanced") {
    for (int k = 0; k < n_classes; ++k) cmd << " -w" << k << " " << weights[k];
  }
  cmd << " " << (dir / "train.txt") << " " << (dir / "model.txt");
  auto r = semloc::test::run(cmd.str());
  ASSERT_EQ(r.exit_code, 0) << cmd.str() << "\n" << r.output;
  r = semloc::test::run("/usr/bin/svm-predict " + std::string(probability ? "-b 1 " : "") + (dir / "test.txt") +
                        " " + (dir / "model.txt") + " " + (dir / "pred.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::vector<std::vector<double>> probs;
  const auto theirs = readLabels(dir / "pred.txt", probability ? &probs : nullptr);
  ASSERT_EQ(theirs.size(), test.y.size());
  EXPECT_EQ(ours.label, theirs);
  const double acc = accuracy(ours.label, test.y);
  std::cout << n_classes << " classes, C=" << C << ": accuracy " << acc << ", n_sv "
            << svm->fitInfo()["n_sv"] << "\n";
  EXPECT_LT(acc, 1.0) << "data should overlap";
  EXPECT_GT(acc, 1.0 / n_classes + 0.1);
  // same number of support vectors as libsvm's own model
  const std::string model = semloc::test::readText(dir / "model.txt");
  const auto pos = model.find("total_sv ");
  ASSERT_NE(pos, std::string::npos);
  EXPECT_EQ(std::stoi(model.substr(pos + 9)), svm->fitInfo()["n_sv"].get<int>());
  if (probability) {
    ASSERT_EQ(ours.score_kind, "probability");
    // svm-predict prints probabilities in libsvm label order: classes appear in training
    // order 0, 1, 2..., so that is class index order here
    for (std::size_t i = 0; i < probs.size(); ++i)
      for (int k = 0; k < n_classes; ++k) EXPECT_NEAR(ours.scores.row(i)[k], probs[i][k], 1e-6);
  }
}

TEST(Svm, AgreesWithSvmTrainTwoClasses) { agreeWithLibsvmTools(2, 1.0, 1.0, "none", false); }
TEST(Svm, AgreesWithSvmTrainThreeClassesOneVsOne) { agreeWithLibsvmTools(3, 10.0, 2.0, "none", false); }
TEST(Svm, AgreesWithSvmTrainFourClassesBalanced) { agreeWithLibsvmTools(4, 100.0, 0.5, "balanced", false); }
// libsvm's probability CV uses rand(); svm-train never seeds it (glibc: as srand(1)), semloc does srand(seed=1)
TEST(Svm, AgreesWithSvmTrainProbabilities) { agreeWithLibsvmTools(3, 1.0, 1.0, "none", true); }

TEST(Svm, IdenticalWithOneAndTwoThreads) {
  auto train = toyData(3, 25, 12, 0.6, 21), test = toyData(3, 20, 12, 0.6, 22);
  PredictionSet a, b;
  Json ia, ib;
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
    auto svm = makeSvm({"cv_folds=4", "cv_split=random", "seed=9"});
    svm->fit(train.x, train.y, 3);
    a = svm->predict(test.x);
    ia = svm->fitInfo();
  }
  {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
    auto svm = makeSvm({"cv_folds=4", "cv_split=random", "seed=9"});
    svm->fit(train.x, train.y, 3);
    b = svm->predict(test.x);
    ib = svm->fitInfo();
  }
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.scores.data, b.scores.data);
  EXPECT_EQ(ia.dump(), ib.dump());
  // another seed changes the random folds (and so, here, at least one CV accuracy)
  auto svm = makeSvm({"cv_folds=4", "cv_split=random", "seed=10"});
  svm->fit(train.x, train.y, 3);
  EXPECT_NE(svm->fitInfo()["cv"]["grid"].dump(), ia["cv"]["grid"].dump());
  // blocks: the same with 1 and 2 threads too, and the seed does not matter
  Json ja, jb;
  for (int threads : {1, 2}) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
    auto s = makeSvm({"cv_folds=4", std::string("seed=") + (threads == 1 ? "9" : "10")});
    s->fit(train.x, train.y, 3);
    (threads == 1 ? ja : jb) = s->fitInfo()["cv"]["grid"];
  }
  EXPECT_EQ(ja.dump(), jb.dump());
}

TEST(Svm, CvSplitDefaultsToBlocksAndIsRecorded) {
  const auto& info = ClassifierRegistry::instance().get("svm");
  const Params defaults = resolveParams(info.params, {}, "classifier svm");
  EXPECT_EQ(defaults.str("cv_split"), "blocks");
  auto train = toyData(3, 20, 8, 0.6, 31);
  auto svm = makeSvm({"cv_folds=4"});
  svm->fit(train.x, train.y, 3);
  const Json cv = svm->fitInfo()["cv"];
  EXPECT_EQ(cv["split"], "blocks");
  EXPECT_EQ(cv["folds"], 4);
  auto random = makeSvm({"cv_folds=4", "cv_split=random"});
  random->fit(train.x, train.y, 3);
  EXPECT_EQ(random->fitInfo()["cv"]["split"], "random");
  // no search, no "cv"
  auto none = makeSvm({"cv_folds=0", "cv_split=random"});
  none->fit(train.x, train.y, 3);
  EXPECT_FALSE(none->fitInfo().contains("cv"));
}

// cv_split=random is the grid search as it was before blocks existed
// (stratifiedFolds(y, n, cv_folds, seed)): the held-out hit counts out of 75 of
// every grid point, C-major within gamma_scale, recorded from that code.
TEST(Svm, RandomCvSplitReproducesTheStratifiedGridSearch) {
  const auto train = toyData(3, 25, 12, 0.6, 21);
  const std::vector<std::pair<std::string, std::vector<long>>> golden = {
      {"seed=9", {53, 73, 73, 74, 74, 53, 74, 73, 73, 73, 54, 74, 73, 73, 73, 54, 74, 72, 72, 72, 51, 72, 72, 72, 72}},
      {"seed=10", {52, 71, 69, 70, 70, 52, 72, 70, 70, 70, 53, 73, 72, 72, 72, 51, 71, 72, 72, 72, 50, 69, 70, 70, 70}}};
  for (const auto& [seed, hits] : golden) {
    auto svm = makeSvm({"cv_folds=4", "cv_split=random", seed});
    svm->fit(train.x, train.y, 3);
    const Json info = svm->fitInfo();
    ASSERT_EQ(info["cv"]["grid"].size(), hits.size()) << seed;
    std::vector<long> got;
    for (const auto& g : info["cv"]["grid"]) got.push_back(std::lround(g["accuracy"].get<double>() * 75));
    EXPECT_EQ(got, hits) << seed;
    EXPECT_EQ(info["C"].get<double>(), 1.0) << seed;
    EXPECT_EQ(info["gamma_scale"].get<double>(), 1.0) << seed;
    EXPECT_EQ(info["cv"]["split"], "random");
    EXPECT_EQ(info["cv"]["seed"], seed == "seed=9" ? 9 : 10);
  }
  // the default blocks search on the same rows is another search
  auto blocks = makeSvm({"cv_folds=4", "seed=9"});
  blocks->fit(train.x, train.y, 3);
  const Json grid = blocks->fitInfo()["cv"]["grid"];
  std::vector<long> got;
  for (const auto& g : grid) got.push_back(std::lround(g["accuracy"].get<double>() * 75));
  ASSERT_EQ(got.size(), golden[0].second.size());
  EXPECT_NE(got, golden[0].second);
}

// The rows of one room come in a run; a block of the grid search may then
// hold a class its training part lacks, or leave a training part of one class.
TEST(Svm, GridSearchBlocksWithClassesAbsentFromTraining) {
  const Toy t = classFirst(toyData(3, 10, 8, 0.0, 7), 2);  // class 2 in rows 0-9 only, then classes 0 and 1 alternating
  auto svm = makeSvm({"cv_folds=3"});  // blocks of 10: the first is class 2 only
  ASSERT_NO_THROW(svm->fit(t.x, t.y, 3));
  const Json info = svm->fitInfo();
  for (const auto& g : info["cv"]["grid"]) EXPECT_LE(g["accuracy"].get<double>(), 2.0 / 3.0 + 1e-12) << g.dump();
  EXPECT_DOUBLE_EQ(info["cv_accuracy"].get<double>(), 2.0 / 3.0);  // every row of the two mixed blocks right
  EXPECT_EQ(svm->predict(t.x).label, t.y);  // the final model sees all three classes

  // rows 0-9 class 1, rows 10-29 class 0: block 0's training part is class 0 only
  std::vector<std::int32_t> y(30, 0);
  for (int i = 0; i < 10; ++i) y[i] = 1;
  auto runs = makeSvm({"cv_folds=3"});
  ASSERT_NO_THROW(runs->fit(t.x, y, 2));
  EXPECT_LE(runs->fitInfo()["cv_accuracy"].get<double>(), 2.0 / 3.0 + 1e-12);
  const auto p = runs->predict(t.x);
  ASSERT_EQ(p.scores.cols, 2u);
}

// ---------------------------------------------------------------- kernel=intersection

/// Saves c's /model into a file and hands the group to `look`.
static void withSavedModel(const Classifier& c, const std::string& path, const std::function<void(const H5Group&)>& look) {
  {
    H5Writer w(path);
    auto g = w.root().group("model");
    c.save(g);
    w.commit();
  }
  H5Reader r(path);
  look(r.root().openGroup("model"));
}

static void agreeWithSklearnIntersection(int n_classes, double C, const std::string& class_weight) {
  if (!semloc::test::haveSklearn()) GTEST_SKIP() << "no python3 with numpy and scikit-learn";
  auto train = toyData(n_classes, 30, 10, 0.75, 41), test = toyData(n_classes, 25, 10, 0.75, 42);
  std::ostringstream c;
  c.precision(17);
  c << "C=" << C;
  auto svm = makeSvm({"kernel=intersection", "cv_folds=0", c.str(), "class_weight=" + class_weight});
  svm->fit(train.x, train.y, n_classes);
  const auto ours = svm->predict(test.x);
  Json params = {{"C", C}, {"eps", 1e-3}};
  if (class_weight == "balanced") params["class_weight"] = "balanced";
  const Json ref = semloc::test::sklearnReference("svc_intersection", train.x, train.y, test.x, params);

  // the same support vectors (rows of the training set), per class too
  semloc::test::TempDir dir("svm-int");
  std::vector<std::int64_t> sv;
  withSavedModel(*svm, dir / "m.h5", [&](const H5Group& g) { g.read("sv_train_index", sv); });
  std::sort(sv.begin(), sv.end());
  EXPECT_EQ(Json(sv), ref["support"]);
  const Json info = svm->fitInfo();
  for (int k = 0; k < n_classes; ++k)
    EXPECT_EQ(info["n_sv_per_class"][std::to_string(k)].get<int>(), ref["n_support"][k].get<int>()) << k;
  // the same decision values (per class, the mean of its one-vs-one values) and labels
  ASSERT_EQ(ref["mean_ovo"].size(), test.x.rows);
  double worst = 0.0;
  for (std::size_t r = 0; r < test.x.rows; ++r)
    for (int k = 0; k < n_classes; ++k)
      worst = std::max(worst, std::abs(ours.scores.row(r)[k] - ref["mean_ovo"][r][k].get<double>()));
  std::cout << n_classes << " classes, C=" << C << " " << class_weight << ": n_sv " << sv.size()
            << ", largest |decision - sklearn's| " << worst << "\n";
  EXPECT_LT(worst, 1e-4);
  EXPECT_EQ(Json(ours.label), ref["pred"]);
  const double acc = accuracy(ours.label, test.y);
  EXPECT_LT(acc, 1.0) << "data should overlap";
  EXPECT_GT(acc, 1.0 / n_classes + 0.1);
}

TEST(Svm, IntersectionAgreesWithSklearnTwoClasses) { agreeWithSklearnIntersection(2, 1.0, "none"); }
TEST(Svm, IntersectionAgreesWithSklearnThreeClasses) { agreeWithSklearnIntersection(3, 10.0, "none"); }
TEST(Svm, IntersectionAgreesWithSklearnFourClassesBalanced) { agreeWithSklearnIntersection(4, 100.0, "balanced"); }

TEST(Svm, IntersectionSearchesCAlone) {
  auto train = toyData(3, 20, 8, 0.6, 31), test = toyData(3, 10, 8, 0.6, 32);
  auto svm = makeSvm({"kernel=intersection", "cv_folds=4"});
  svm->fit(train.x, train.y, 3);
  const Json info = svm->fitInfo();
  EXPECT_EQ(info["kernel"], "intersection");
  ASSERT_EQ(info["cv"]["grid"].size(), 5u);  // c_grid alone, no gamma_scale_grid
  double best = -1.0, best_c = 0.0;
  for (const auto& g : info["cv"]["grid"]) {
    EXPECT_EQ(g.size(), 2u) << g.dump();  // C and accuracy
    if (g["accuracy"].get<double>() > best) {
      best = g["accuracy"].get<double>();
      best_c = g["C"].get<double>();
    }
  }
  EXPECT_EQ(info["cv_accuracy"].get<double>(), best);
  EXPECT_EQ(info["C"].get<double>(), best_c);  // the first best: the smaller C
  EXPECT_FALSE(info.contains("gamma"));
  EXPECT_EQ(svm->tunedParams(), Json({{"C", best_c}, {"cv_folds", 0}}));
  // the tuned parameters refit the same model without a search
  std::vector<std::string> tuned = {"kernel=intersection", "cv_folds=0"};
  std::ostringstream c;
  c.precision(17);
  c << "C=" << best_c;
  tuned.push_back(c.str());
  auto again = makeSvm(tuned);
  again->fit(train.x, train.y, 3);
  EXPECT_EQ(again->predict(test.x).scores.data, svm->predict(test.x).scores.data);
  // chi2 (the default) keeps its fit_info without a kernel key
  auto chi2 = makeSvm({"cv_folds=0"});
  chi2->fit(train.x, train.y, 3);
  EXPECT_FALSE(chi2->fitInfo().contains("kernel"));
}

TEST(Svm, IntersectionIdenticalWithOneAndTwoThreads) {
  auto train = toyData(3, 25, 12, 0.6, 21), test = toyData(3, 20, 12, 0.6, 22);
  PredictionSet p[2];
  Json info[2];
  for (int t : {0, 1}) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, t + 1);
    auto svm = makeSvm({"kernel=intersection", "cv_folds=4"});
    svm->fit(train.x, train.y, 3);
    p[t] = svm->predict(test.x);
    info[t] = svm->fitInfo();
  }
  EXPECT_EQ(p[0].label, p[1].label);
  EXPECT_EQ(p[0].scores.data, p[1].scores.data);
  EXPECT_EQ(info[0].dump(), info[1].dump());
}

TEST(Svm, IntersectionRefusesNegativeValuesNamingTheKernel) {
  auto t = toyData(2, 5, 4, 0.0, 1);
  auto neg = t;
  neg.x.data[5] = -0.25f;  // row 1
  auto svm = makeSvm({"kernel=intersection", "cv_folds=0"});
  std::string m = semloc::test::errorOf([&] { svm->fit(neg.x, neg.y, 2); });
  EXPECT_NE(m.find("classifier svm: row 1 has a negative or non-finite value; the intersection kernel needs "
                   "histograms >= 0"),
            std::string::npos)
      << m;
  svm->fit(t.x, t.y, 2);
  m = semloc::test::errorOf([&] { svm->predict(neg.x); });
  EXPECT_NE(m.find("the intersection kernel needs histograms >= 0"), std::string::npos) << m;
  m = semloc::test::errorOf([&] { makeSvm({"cv_folds=0"})->fit(neg.x, neg.y, 2); });
  EXPECT_NE(m.find("the chi-square kernel needs histograms >= 0"), std::string::npos) << m;
  m = semloc::test::errorOf([&] { makeSvm({"kernel=linear"}); });
  EXPECT_NE(m.find("classifier svm: kernel 'linear' is not one of chi2, intersection"), std::string::npos) << m;
}

// The kernel is in the model: an attribute for intersection only (a chi2
// model's /model group is as before the parameter existed), checked at load.
TEST(Svm, ModelRecordsTheKernelAndLoadChecksIt) {
  semloc::test::TempDir dir("svm-kernel");
  auto train = toyData(3, 15, 8, 0.6, 51), test = toyData(3, 10, 8, 0.6, 52);
  auto chi2 = makeSvm({"cv_folds=0"});
  chi2->fit(train.x, train.y, 3);
  auto inter = makeSvm({"kernel=intersection", "cv_folds=0"});
  inter->fit(train.x, train.y, 3);
  EXPECT_NE(chi2->predict(test.x).scores.data, inter->predict(test.x).scores.data);
  withSavedModel(*chi2, dir / "chi2.h5", [&](const H5Group& g) {
    EXPECT_FALSE(g.hasAttr("kernel"));
    EXPECT_TRUE(g.hasAttr("gamma"));
    EXPECT_TRUE(g.hasAttr("mean_chi2"));
    auto back = makeSvm({"cv_folds=0"});
    back->load(g);
    EXPECT_EQ(back->predict(test.x).scores.data, chi2->predict(test.x).scores.data);
    const std::string m = semloc::test::errorOf([&] { makeSvm({"kernel=intersection"})->load(g); });
    EXPECT_NE(m.find("'chi2' does not match the classifier parameter kernel 'intersection'"), std::string::npos) << m;
  });
  withSavedModel(*inter, dir / "int.h5", [&](const H5Group& g) {
    EXPECT_EQ(g.attrString("kernel"), "intersection");
    EXPECT_FALSE(g.hasAttr("gamma"));
    EXPECT_FALSE(g.hasAttr("gamma_scale"));
    EXPECT_FALSE(g.hasAttr("mean_chi2"));
    auto back = makeSvm({"kernel=intersection"});
    back->load(g);
    const auto a = back->predict(test.x), b = inter->predict(test.x);
    EXPECT_EQ(a.label, b.label);
    EXPECT_EQ(a.scores.data, b.scores.data);
    const std::string m = semloc::test::errorOf([&] { makeSvm({})->load(g); });
    EXPECT_NE(m.find("int.h5"), std::string::npos) << m;
    EXPECT_NE(m.find("'intersection' does not match the classifier parameter kernel 'chi2'"), std::string::npos) << m;
  });
}
