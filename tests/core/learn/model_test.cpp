#include "semloc/model.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/registry.hpp"
#include "semloc/schema.hpp"
#include "test_support.hpp"
#include "toy_histograms.hpp"

using namespace semloc;
using semloc::test::run;
using semloc::test::TempDir;

namespace {

void roundTrip(const std::string& classifier, const std::vector<std::string>& overrides) {
  TempDir dir("model");
  auto train = semloc::test::toyData(3, 20, 10, 0.6, 31), test = semloc::test::toyData(3, 15, 10, 0.6, 32);
  const HistogramSet h = semloc::test::toHistogramSet(train, 3, "seqA");
  const Params p = resolveClassifierParams(classifier, overrides, 5);
  Provenance prov;
  prov.stage = "train";
  Model m = trainModel(h, "train.h5", classifier, p, prov);
  const auto before = m.classifier->predict(test.x);
  writeModel(dir / "model.h5", m.info, *m.classifier);
  const Model back = readModel(dir / "model.h5");
  const auto after = back.classifier->predict(test.x);
  EXPECT_EQ(before.label, after.label);
  EXPECT_EQ(before.scores.data, after.scores.data);
  EXPECT_EQ(before.score_kind, after.score_kind);
  EXPECT_EQ(back.info.classifier, classifier);
  EXPECT_EQ(back.info.classifier_params, m.info.classifier_params);
  EXPECT_EQ(back.info.fit_info, m.info.fit_info);
  EXPECT_EQ(back.info.dim, 10u);
  EXPECT_EQ(back.info.classes.code, h.classes.code);
  EXPECT_EQ(back.info.train_labels, h.frames.label);
  EXPECT_EQ(back.info.train_ids, h.frames.id);
  EXPECT_EQ(back.info.sequence, "seqA");
  EXPECT_EQ(back.info.feature, "shot");
  // saving the loaded model again gives the same bytes (nothing lost)
  writeModel(dir / "again.h5", back.info, *back.classifier);
  EXPECT_TRUE(semloc::test::sameBytes(dir / "model.h5", dir / "again.h5"));
}

}  // namespace

TEST(Model, SvmRoundTripGivesIdenticalPredictions) { roundTrip("svm", {"cv_folds=3"}); }
TEST(Model, SvmProbabilityRoundTrip) { roundTrip("svm", {"cv_folds=0", "probability=true"}); }
TEST(Model, KnnRoundTripGivesIdenticalPredictions) { roundTrip("knn", {"k=5"}); }

TEST(Model, SeedGoesIntoDeclaredSeedParameter) {
  EXPECT_EQ(resolveClassifierParams("svm", {}, 17).integer("seed"), 17);
  EXPECT_EQ(resolveClassifierParams("svm", {}, std::nullopt).integer("seed"), 1);
  EXPECT_THROW(resolveClassifierParams("svm", {"seed=3"}, 17), Error);
  EXPECT_NO_THROW(resolveClassifierParams("knn", {}, 17));  // knn has no seed
  EXPECT_THROW(resolveClassifierParams("nope", {}, 17), Error);
}

TEST(Model, UnlabeledTrainingFramesAreRejected) {
  auto t = semloc::test::toyData(2, 5, 4, 0.0, 1);
  HistogramSet h = semloc::test::toHistogramSet(t, 2, "s");
  h.frames.label[3] = -1;
  try {
    trainModel(h, "some/hist.h5", "knn", resolveClassifierParams("knn", {}, std::nullopt), {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("some/hist.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unlabeled"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------ the executables
class Stages : public ::testing::Test {
 protected:
  void SetUp() override {
    auto train = semloc::test::toyData(3, 12, 8, 0.5, 41), test = semloc::test::toyData(3, 8, 8, 0.5, 42);
    writeHistograms(dir / "train.h5", semloc::test::toHistogramSet(train, 3, "seq2"));
    auto th = semloc::test::toHistogramSet(test, 3, "seq1");
    th.frames.label[0] = -1;  // unlabeled test frames are fine
    writeHistograms(dir / "test.h5", th);
    auto wide = semloc::test::toyData(3, 4, 10, 0.5, 43);
    writeHistograms(dir / "wide.h5", semloc::test::toHistogramSet(wide, 3, "seq3"));
    auto other = semloc::test::toHistogramSet(test, 3, "seq1");
    other.classes.code[2] = "XX";
    writeHistograms(dir / "otherclasses.h5", other);
  }
  std::string train(const std::string& args) { return bin("train") + " " + args; }
  static std::string bin(const std::string& n) { return semloc::test::bin(n); }
  TempDir dir{"stages"};
};

TEST_F(Stages, TrainClassifyValidateRun) {
  for (std::string c : {"svm", "knn"}) {
    auto r = run(bin("train") + " --histograms " + (dir / "train.h5") + " --classifier " + c +
                 " --param " + (c == "svm" ? "cv_folds=3" : "k=3") + " --seed 4 --out " + (dir / (c + ".h5")));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("fit " + c), std::string::npos) << r.output;
    // a model trained with 1 and with 2 threads is the same file
    std::filesystem::copy_file(dir / (c + ".h5"), dir / (c + "-default-threads.h5"));
    for (int threads : {1, 2}) {
      r = run(bin("train") + " --histograms " + (dir / "train.h5") + " --classifier " + c + " --param " +
              (c == "svm" ? "cv_folds=3" : "k=3") + " --seed 4 --out " + (dir / (c + ".h5")) + " --threads " +
              std::to_string(threads));
      ASSERT_EQ(r.exit_code, 0) << r.output;
      EXPECT_TRUE(semloc::test::sameBytes(dir / (c + ".h5"), dir / (c + "-default-threads.h5"))) << threads;
    }
    EXPECT_EQ(artifactKind(dir / (c + ".h5")), "model");
    // same --out (it is recorded in the provenance), the first result copied aside
    const std::string out = dir / (c + "-pred.h5");
    for (int threads : {1, 2}) {
      r = run(bin("classify") + " --model " + (dir / (c + ".h5")) + " --histograms " + (dir / "test.h5") +
              " --out " + out + " --threads " + std::to_string(threads));
      ASSERT_EQ(r.exit_code, 0) << r.output;
      std::filesystem::copy_file(out, dir / (c + "-pred" + std::to_string(threads) + ".h5"));
    }
    EXPECT_TRUE(semloc::test::sameBytes(dir / (c + "-pred1.h5"), dir / (c + "-pred2.h5")));
    const auto p = readPredictions(dir / (c + "-pred1.h5"));
    const auto th = readHistograms(dir / "test.h5");
    EXPECT_EQ(p.frames.id, th.frames.id);
    EXPECT_EQ(p.frames.label, th.frames.label);
    EXPECT_EQ(p.classes.code, th.classes.code);
    EXPECT_EQ(p.classifier, c);
    // same predictions as the library on the same data
    const Model m = readModel(dir / (c + ".h5"));
    EXPECT_EQ(p.predictions.label, m.classifier->predict(th.histograms).label);
    r = run(bin("validate") + " --histograms " + (dir / "train.h5") + " --classifier " + c + " --param " +
            (c == "svm" ? "cv_folds=3" : "k=3") + " --folds 3 --seed 2 --out " + (dir / (c + "-val.json")));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Json j = Json::parse(semloc::test::readText(dir / (c + "-val.json")));
    EXPECT_EQ(j["per_fold"].size(), 3u);
    EXPECT_EQ(j["classifier"], c);
    EXPECT_GT(j["mean_accuracy"].get<double>(), 0.4);
    EXPECT_NE(r.output.find("mean accuracy"), std::string::npos);
  }
}

TEST_F(Stages, HelpListsClassifiersAndParams) {
  for (const char* s : {"train", "validate"}) {
    auto r = run(bin(s) + " --help");
    EXPECT_EQ(r.exit_code, 0);
    for (const char* word : {"svm", "knn", "gamma_scale_grid", "cv_folds", "class_weight", "distance"})
      EXPECT_NE(r.output.find(word), std::string::npos) << s << " --help lacks " << word << "\n" << r.output;
  }
}

TEST_F(Stages, BadInputsFailNamingTheFile) {
  auto expectFail = [](const semloc::test::RunResult& r, const std::string& name, const std::string& what) {
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(name), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
  };
  const std::string model = dir / "m.h5";
  ASSERT_EQ(run(bin("train") + " --histograms " + (dir / "train.h5") + " --classifier knn --out " + model).exit_code, 0);
  // missing files
  expectFail(run(bin("train") + " --histograms " + (dir / "nope.h5") + " --classifier knn --out " + (dir / "x.h5")),
             "nope.h5", "no such");
  expectFail(run(bin("classify") + " --model " + (dir / "nomodel.h5") + " --histograms " + (dir / "test.h5") +
                 " --out " + (dir / "p.h5")),
             "nomodel.h5", "no such");
  // wrong artifact kind: a histograms file as the model, a model as histograms
  expectFail(run(bin("classify") + " --model " + (dir / "test.h5") + " --histograms " + (dir / "test.h5") +
                 " --out " + (dir / "p.h5")),
             "test.h5", "'histograms' artifact");
  expectFail(run(bin("train") + " --histograms " + model + " --classifier knn --out " + (dir / "x.h5")), "m.h5",
             "'model' artifact");
  // dimension mismatch, class list mismatch
  expectFail(run(bin("classify") + " --model " + model + " --histograms " + (dir / "wide.h5") + " --out " +
                 (dir / "p.h5")),
             "wide.h5", "dimension 10");
  expectFail(run(bin("classify") + " --model " + model + " --histograms " + (dir / "otherclasses.h5") +
                 " --out " + (dir / "p.h5")),
             "otherclasses.h5", "class list");
  // unlabeled frames in training, unknown classifier, bad parameter
  expectFail(run(bin("train") + " --histograms " + (dir / "test.h5") + " --classifier knn --out " + (dir / "x.h5")),
             "test.h5", "unlabeled");
  expectFail(run(bin("train") + " --histograms " + (dir / "train.h5") + " --classifier forest --out " +
                 (dir / "x.h5")),
             "forest", "unknown");
  expectFail(run(bin("train") + " --histograms " + (dir / "train.h5") + " --classifier svm --param gamma=3 --out " +
                 (dir / "x.h5")),
             "gamma", "svm");
  EXPECT_FALSE(std::filesystem::exists(dir / "p.h5"));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.h5"));
}

// ------------------------------------------------------------ TF-IDF and early fusion (issue 21)
namespace {

/// Two "features" of the same frames: block a informative, block b the same
/// frames seen through another toy draw (other dimension), same ids and labels.
struct TwoBlocks {
  HistogramSet a, b;
};

TwoBlocks twoBlocks(int per_class, std::uint32_t seed, const std::string& seq) {
  TwoBlocks t;
  t.a = semloc::test::toHistogramSet(semloc::test::toyData(3, per_class, 8, 0.5, seed), 3, seq);
  t.b = semloc::test::toHistogramSet(semloc::test::toyData(3, per_class, 6, 0.7, seed + 100), 3, seq);
  t.b.feature = "fpfh";
  t.b.codebook = "b-words";
  t.a.codebook = "a-words";
  return t;
}

std::string writeMatrix(const std::string& path, const Matrix& x) {
  std::ofstream f(path);
  f.precision(9);
  for (std::size_t r = 0; r < x.rows; ++r)
    for (std::size_t c = 0; c < x.cols; ++c) f << x.row(r)[c] << (c + 1 == x.cols ? "\n" : " ");
  return path;
}

}  // namespace

TEST(ModelTfidf, IdfAndTransformMatchScikitLearn) {
  TempDir dir("tfidf");
  auto toy = semloc::test::toyData(3, 10, 12, 0.4, 77);
  for (std::size_t c = 0; c < toy.x.cols; c += 3) toy.x.row(0)[c] = 0.0f;  // some more zero counts
  for (std::size_t c = 0; c < toy.x.cols; ++c) toy.x.row(1)[c] = 0.0f;     // an empty frame stays empty
  const HistogramSet h = semloc::test::toHistogramSet(toy, 3, "s");
  InputOptions in;
  in.tfidf = true;
  Model m = trainModelOn({h}, {"train.h5"}, "knn", resolveClassifierParams("knn", {"k=3"}, std::nullopt), {}, 3, in);
  ASSERT_EQ(m.info.idf.size(), 12u);
  EXPECT_EQ(m.info.tfidf_blocks, std::vector<std::uint8_t>{1});
  EXPECT_EQ(m.info.tfidf_frames, 30u);
  EXPECT_TRUE(m.info.blocks.empty());
  writeModel(dir / "model.h5", m.info, *m.classifier);
  const Matrix y = modelInput(m.info, toy.x);
  writeMatrix(dir / "x.txt", toy.x);
  writeMatrix(dir / "y.txt", y);
  // the independent implementation: scikit-learn's TfidfTransformer (smooth_idf, l1 rows), idf from the model file
  const std::string py =
      "import numpy as np, h5py\n"
      "from sklearn.feature_extraction.text import TfidfTransformer\n"
      "x = np.loadtxt('" + (dir / "x.txt") + "'); y = np.loadtxt('" + (dir / "y.txt") + "')\n"
      "t = TfidfTransformer(norm='l1', smooth_idf=True, sublinear_tf=False).fit(x)\n"
      "idf = h5py.File('" + (dir / "model.h5") + "', 'r')['tfidf/idf'][:]\n"
      "print('idf %.3g' % np.abs(idf - t.idf_).max())\n"
      "print('rows %.3g' % np.abs(t.transform(x).toarray() - y).max())\n";
  {
    std::ofstream f(dir / "check.py");
    f << py;
  }
  auto r = run("/usr/bin/python3 " + (dir / "check.py") + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  double idf_err = 1, row_err = 1;
  ASSERT_EQ(std::sscanf(r.output.c_str(), "idf %lf\nrows %lf", &idf_err, &row_err), 2) << r.output;
  EXPECT_LT(idf_err, 1e-12) << r.output;
  EXPECT_LT(row_err, 1e-6) << r.output;
  for (std::size_t c = 0; c < 12; ++c) EXPECT_EQ(y.row(1)[c], 0.0f);
  // the model file round-trips, and predicts through the same transform
  const Model back = readModel(dir / "model.h5");
  EXPECT_EQ(back.info.idf, m.info.idf);
  EXPECT_EQ(predictCalibrated(back, toy.x).label, m.classifier->predict(y).label);
  writeModel(dir / "again.h5", back.info, *back.classifier);
  EXPECT_TRUE(semloc::test::sameBytes(dir / "model.h5", dir / "again.h5"));
}

TEST(ModelTfidf, RefusedOnSignedAndGlobalEncodings) {
  for (const char* enc : {"global", "vlad", "fisher"}) {
    HistogramSet h = semloc::test::toHistogramSet(semloc::test::toyData(2, 5, 4, 0.0, 1), 2, "s");
    h.encoding = enc;
    InputOptions in;
    in.tfidf = true;
    const auto e = semloc::test::errorOf([&] {
      trainModelOn({h}, {"dir/h.h5"}, "knn", resolveClassifierParams("knn", {}, std::nullopt), {}, 0, in);
    });
    EXPECT_NE(e.find("dir/h.h5"), std::string::npos) << e;
    EXPECT_NE(e.find(std::string("'") + enc + "'"), std::string::npos) << e;
  }
}

TEST(ModelFusion, OneHistogramsWithoutTfidfIsTrainModelByteForByte) {
  TempDir dir("fusion1");
  const auto t = twoBlocks(8, 5, "s");
  const Params p = resolveClassifierParams("svm", {"cv_folds=3"}, 1);
  Model a = trainModel(t.a, "a.h5", "svm", p, {});
  Model b = trainModelOn({t.a}, {"a.h5"}, "svm", p, {}, 5, InputOptions{});
  writeModel(dir / "a.h5", a.info, *a.classifier);
  writeModel(dir / "b.h5", b.info, *b.classifier);
  EXPECT_TRUE(semloc::test::sameBytes(dir / "a.h5", dir / "b.h5"));
  H5Reader r(dir / "b.h5");
  EXPECT_FALSE(r.root().has("inputs"));
  EXPECT_FALSE(r.root().has("tfidf"));
}

TEST(ModelFusion, WeightsChosenByCvRecordedAndApplied) {
  TempDir dir("fusion2");
  const auto t = twoBlocks(10, 9, "s");
  const Params p = resolveClassifierParams("svm", {"cv_folds=3"}, 1);
  InputOptions in;
  in.weight_grid = {0.5, 1, 2};
  Model m = trainModelOn({t.a, t.b}, {"a.h5", "b.h5"}, "svm", p, {}, 5, in);
  ASSERT_EQ(m.info.blocks.size(), 2u);
  EXPECT_EQ(m.info.dim, 14u);
  EXPECT_EQ(m.info.encoding, "fused");
  EXPECT_EQ(m.info.feature, "shot+fpfh");
  EXPECT_EQ(m.info.blocks[0].weight, 1.0);
  EXPECT_EQ(m.info.blocks[1].codebook, "b-words");
  const Json& f = m.info.fit_info["fusion"];
  ASSERT_EQ(f["table"].size(), 3u) << f.dump();
  // the chosen weight is the table's best (ties: nearest 1)
  double best = -1, best_w = 0;
  for (const auto& row : f["table"]) {
    const double acc = row["cv_accuracy"].get<double>(), w = row["weights"][1].get<double>();
    if (acc > best || (acc == best && std::abs(std::log(w)) < std::abs(std::log(best_w)))) {
      best = acc;
      best_w = w;
    }
  }
  EXPECT_EQ(m.info.blocks[1].weight, best_w) << f.dump();
  EXPECT_EQ(f["weights"][1].get<double>(), best_w);
  EXPECT_EQ(m.info.fit_info["cv_accuracy"].get<double>(), best) << "the final fit is the best candidate's";
  // modelInput: block 2 times its weight, block 1 as is
  const Matrix raw = concatColumns({t.a.histograms, t.b.histograms});
  const Matrix x = modelInput(m.info, raw);
  EXPECT_EQ(x.row(3)[2], raw.row(3)[2]);
  EXPECT_EQ(x.row(3)[9], static_cast<float>(static_cast<double>(raw.row(3)[9]) * best_w));
  // round trip
  writeModel(dir / "m.h5", m.info, *m.classifier);
  const Model back = readModel(dir / "m.h5");
  EXPECT_EQ(back.info.blocks[1].weight, best_w);
  EXPECT_EQ(back.info.blocks[1].feature, "fpfh");
  EXPECT_EQ(predictCalibrated(back, raw).scores.data, predictCalibrated(m, raw).scores.data);
  writeModel(dir / "again.h5", back.info, *back.classifier);
  EXPECT_TRUE(semloc::test::sameBytes(dir / "m.h5", dir / "again.h5"));
  // the inputs it accepts: the blocks in order
  EXPECT_NO_THROW(checkHistogramsAgainstModel(back, "m.h5", std::vector<HistogramSet>{t.a, t.b}, std::vector<std::string>{"a.h5", "b.h5"}));
  auto e = semloc::test::errorOf([&] { checkHistogramsAgainstModel(back, "m.h5", std::vector<HistogramSet>{t.b, t.a}, std::vector<std::string>{"b.h5", "a.h5"}); });
  EXPECT_NE(e.find("b.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("block 1 of 2"), std::string::npos) << e;
  e = semloc::test::errorOf([&] { checkHistogramsAgainstModel(back, "m.h5", t.a, "a.h5"); });
  EXPECT_NE(e.find("1 histograms artifact(s) given"), std::string::npos) << e;
  auto other = t.b;
  other.codebook = "other-words";
  e = semloc::test::errorOf([&] { checkHistogramsAgainstModel(back, "m.h5", std::vector<HistogramSet>{t.a, other}, std::vector<std::string>{"a.h5", "o.h5"}); });
  EXPECT_NE(e.find("o.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("other-words"), std::string::npos) << e;
}

TEST(ModelFusion, TfidfWeightsOnlyTheBowBlocksOfAFusedInput) {
  auto t = twoBlocks(6, 3, "s");
  t.b.encoding = "global";
  InputOptions in;
  in.tfidf = true;
  in.weight_grid = {1};
  Model m = trainModelOn({t.a, t.b}, {"a.h5", "b.h5"}, "knn", resolveClassifierParams("knn", {}, std::nullopt), {}, 0,
                         in);
  EXPECT_EQ(m.info.tfidf_blocks, (std::vector<std::uint8_t>{1, 0}));
  const Matrix raw = concatColumns({t.a.histograms, t.b.histograms});
  const Matrix x = modelInput(m.info, raw);
  for (std::size_t c = 8; c < 14; ++c) EXPECT_EQ(x.row(2)[c], raw.row(2)[c]);  // the global block untouched
  double sum = 0;
  for (std::size_t c = 0; c < 8; ++c) sum += x.row(2)[c];
  EXPECT_NEAR(sum, 1.0, 1e-6);
  t.a.encoding = "global";
  const auto e = semloc::test::errorOf([&] {
    trainModelOn({t.a, t.b}, {"a.h5", "b.h5"}, "knn", resolveClassifierParams("knn", {}, std::nullopt), {}, 0, in);
  });
  EXPECT_NE(e.find("none of the histograms"), std::string::npos) << e;
}

TEST(ModelFusion, BlocksOfOtherFramesAreRefusedNamingTheFile) {
  const Params p = resolveClassifierParams("knn", {}, std::nullopt);
  auto t = twoBlocks(5, 1, "s");
  std::swap(t.b.frames.id[0], t.b.frames.id[1]);
  auto e = semloc::test::errorOf([&] { trainModelOn({t.a, t.b}, {"a.h5", "b.h5"}, "knn", p, {}, 0, {}); });
  EXPECT_NE(e.find("b.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("same frames"), std::string::npos) << e;
  t = twoBlocks(5, 1, "s");
  t.b.frames.label[0] = (t.b.frames.label[0] + 1) % 3;
  e = semloc::test::errorOf([&] { trainModelOn({t.a, t.b}, {"a.h5", "b.h5"}, "knn", p, {}, 0, {}); });
  EXPECT_NE(e.find("labels differ"), std::string::npos) << e;
  t = twoBlocks(5, 1, "s");
  t.b.classes.code[1] = "XX";
  e = semloc::test::errorOf([&] { trainModelOn({t.a, t.b}, {"a.h5", "b.h5"}, "knn", p, {}, 0, {}); });
  EXPECT_NE(e.find("class list"), std::string::npos) << e;
  const auto u = twoBlocks(6, 1, "other");
  e = semloc::test::errorOf([&] { trainModelOn({t.a, u.b}, {"a.h5", "u.h5"}, "knn", p, {}, 0, {}); });
  EXPECT_NE(e.find("u.h5"), std::string::npos) << e;
}

// A model trained before a parameter existed (svm's kernel) does not record
// it: it is read with the parameter's default, which it had, and predicts as
// it did.
TEST(Model, AParameterAddedSinceTheModelWasWrittenTakesItsDefault) {
  TempDir dir("model-old");
  auto train = semloc::test::toyData(3, 20, 10, 0.6, 31), test = semloc::test::toyData(3, 15, 10, 0.6, 32);
  const HistogramSet h = semloc::test::toHistogramSet(train, 3, "seqA");
  Provenance prov;
  prov.stage = "train";
  Model m = trainModel(h, "train.h5", "svm", resolveClassifierParams("svm", {"cv_folds=3"}, 5), prov);
  ASSERT_TRUE(m.info.classifier_params.contains("kernel"));
  m.info.classifier_params.erase("kernel");
  writeModel(dir / "old.h5", m.info, *m.classifier);
  const Model back = readModel(dir / "old.h5");
  EXPECT_EQ(back.info.classifier_params.at("kernel"), "chi2");
  EXPECT_EQ(back.classifier->predict(test.x).label, m.classifier->predict(test.x).label);
}
