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
