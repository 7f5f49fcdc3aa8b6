// Fusion through the executables (issue 21): train with several --histograms
// (early fusion: weights recorded, classify takes the same list, a wrong
// order or count refused), train --tfidf, the fuse stage (late fusion: scores
// sum to 1, weights recorded, deterministic, bad inputs refused) and score on
// its output. Tiny toy histograms, no clouds.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "semloc/h5io.hpp"
#include "semloc/model.hpp"
#include "semloc/schema.hpp"
#include "test_support.hpp"
#include "toy_histograms.hpp"

using namespace semloc;
using semloc::test::bin;
using semloc::test::run;
using semloc::test::TempDir;

namespace {

class Fusion : public ::testing::Test {
 protected:
  void SetUp() override {
    for (auto [seq, per, seed] : {std::tuple{"train", 12, 11u}, std::tuple{"test", 8, 21u}}) {
      auto a = test::toHistogramSet(test::toyData(3, per, 8, 0.6, seed), 3, seq);
      auto b = test::toHistogramSet(test::toyData(3, per, 6, 0.8, seed + 1), 3, seq);
      a.codebook = "a-words";
      b.feature = "fpfh";
      b.codebook = "b-words";
      auto g = test::toHistogramSet(test::toyData(3, per, 10, 0.7, seed + 2), 3, seq);
      g.encoding = "global";
      g.feature = "esf";
      g.detector = "none";
      writeHistograms(dir / (std::string("a-") + seq + ".h5"), a);
      writeHistograms(dir / (std::string("b-") + seq + ".h5"), b);
      writeHistograms(dir / (std::string("g-") + seq + ".h5"), g);
    }
  }
  std::string p(const std::string& f) const { return dir / f; }
  void must(const std::string& cmd) {
    auto r = run(cmd + " 2>&1");
    ASSERT_EQ(r.exit_code, 0) << cmd << "\n" << r.output;
  }
  static void expectFails(const semloc::test::RunResult& r, const std::string& name, const std::string& what) {
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(name), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
  }
  TempDir dir{"fusion"};
};

}  // namespace

TEST_F(Fusion, EarlyFusionTrainRecordsWeightsAndClassifyTakesTheSameList) {
  const std::string train = bin("train") + " --classifier svm --param cv_folds=3 --fusion-weights 0.5,1,2";
  must(train + " --histograms " + p("a-train.h5") + " --histograms " + p("b-train.h5") + " --histograms " +
       p("g-train.h5") + " --out " + p("m.h5") + " --threads 1");
  // the same file with 2 threads
  must(train + " --histograms " + p("a-train.h5") + " --histograms " + p("b-train.h5") + " --histograms " +
       p("g-train.h5") + " --out " + p("m2.h5") + " --threads 2");
  EXPECT_TRUE(test::sameBytes(p("m.h5"), p("m2.h5")));  // --out is not recorded
  const Model m = readModel(p("m.h5"));
  ASSERT_EQ(m.info.blocks.size(), 3u);
  EXPECT_EQ(m.info.feature, "shot+fpfh+esf");
  const Json& f = m.info.fit_info["fusion"];
  EXPECT_EQ(f["table"].size(), 6u) << f.dump();  // blocks 2 and 3, three candidates each
  EXPECT_EQ(f["weights"][0].get<double>(), 1.0);
  for (std::size_t b = 0; b < 3; ++b) EXPECT_EQ(f["weights"][b].get<double>(), m.info.blocks[b].weight);
  EXPECT_EQ(m.info.prov.params["fusion_weight_grid"], Json::array({0.5, 1, 2}));
  EXPECT_EQ(m.info.prov.inputs.size(), 3u);

  const std::string classify = bin("classify") + " --model " + p("m.h5");
  must(classify + " --histograms " + p("a-test.h5") + " --histograms " + p("b-test.h5") + " --histograms " +
       p("g-test.h5") + " --out " + p("pred.h5"));
  const auto pred = readPredictions(p("pred.h5"));
  EXPECT_EQ(pred.predictions.score_kind, "calibrated");
  // the library on the same rows gives the same predictions
  const Matrix raw = concatColumns({readHistograms(p("a-test.h5")).histograms, readHistograms(p("b-test.h5")).histograms,
                                    readHistograms(p("g-test.h5")).histograms});
  EXPECT_EQ(pred.predictions.scores.data, predictCalibrated(m, raw).scores.data);
  // wrong order, wrong count: refused naming the file, nothing written
  expectFails(run(classify + " --histograms " + p("b-test.h5") + " --histograms " + p("a-test.h5") + " --histograms " +
                  p("g-test.h5") + " --out " + p("bad.h5") + " 2>&1"),
              "b-test.h5", "block 1 of 3");
  expectFails(run(classify + " --histograms " + p("a-test.h5") + " --out " + p("bad.h5") + " 2>&1"), "a-test.h5",
              "reads 3");
  // test histograms of another dictionary for block 2
  auto other = readHistograms(p("b-test.h5"));
  other.codebook = "other-words";
  writeHistograms(p("o-test.h5"), other);
  expectFails(run(classify + " --histograms " + p("a-test.h5") + " --histograms " + p("o-test.h5") + " --histograms " +
                  p("g-test.h5") + " --out " + p("bad.h5") + " 2>&1"),
              "o-test.h5", "other-words");
  EXPECT_FALSE(std::filesystem::exists(p("bad.h5")));
  // localize runs one feature's recipe: a fused model is refused
  expectFails(run(bin("localize") + " --model " + p("m.h5") + " " + p("none.pcd") + " 2>&1"), "m.h5",
              "early-fused model of 3 histograms");
  // train: blocks of another walk refused
  expectFails(run(train + " --histograms " + p("a-train.h5") + " --histograms " + p("b-test.h5") + " --out " +
                  p("bad.h5") + " 2>&1"),
              "b-test.h5", "sequence");
  expectFails(run(bin("train") + " --classifier svm --histograms " + p("a-train.h5") + " --histograms " +
                  p("b-train.h5") + " --fusion-weights 1,0 --out " + p("bad.h5") + " 2>&1"),
              "--fusion-weights", "'0'");
  EXPECT_FALSE(std::filesystem::exists(p("bad.h5")));
}

TEST_F(Fusion, DefaultTrainWritesNoFusionOrTfidfAndTfidfIsRecordedWhenAsked) {
  must(bin("train") + " --classifier knn --histograms " + p("a-train.h5") + " --out " + p("plain.h5"));
  {
    H5Reader r(p("plain.h5"));
    EXPECT_FALSE(r.root().has("tfidf"));
    EXPECT_FALSE(r.root().has("inputs"));
    const Json params = Json::parse(r.root().attrString(schema::kParams));
    EXPECT_FALSE(params.contains("tfidf"));
    EXPECT_FALSE(params.contains("fusion_weight_grid"));
  }
  must(bin("train") + " --classifier knn --tfidf --histograms " + p("a-train.h5") + " --out " + p("tfidf.h5"));
  const Model m = readModel(p("tfidf.h5"));
  EXPECT_EQ(m.info.idf.size(), 8u);
  EXPECT_EQ(m.info.prov.params["tfidf"], "smooth");
  must(bin("classify") + " --model " + p("tfidf.h5") + " --histograms " + p("a-test.h5") + " --out " + p("tp.h5"));
  EXPECT_EQ(readPredictions(p("tp.h5")).predictions.label,
            predictCalibrated(m, readHistograms(p("a-test.h5")).histograms).label);
  expectFails(run(bin("train") + " --classifier knn --tfidf --histograms " + p("g-train.h5") + " --out " + p("bad.h5") +
                  " 2>&1"),
              "g-train.h5", "'global'");
  EXPECT_FALSE(std::filesystem::exists(p("bad.h5")));
}

TEST_F(Fusion, FuseCombinesCalibratedPredictionsDeterministically) {
  for (const char* b : {"a", "b"}) {
    must(bin("train") + " --classifier svm --param cv_folds=3 --histograms " + p(std::string(b) + "-train.h5") +
         " --out " + p(std::string("m") + b + ".h5"));
    must(bin("classify") + " --model " + p(std::string("m") + b + ".h5") + " --histograms " +
         p(std::string(b) + "-test.h5") + " --out " + p(std::string("p") + b + ".h5"));
  }
  const std::string fuse = bin("fuse") + " --predictions " + p("pa.h5") + " --predictions " + p("pb.h5") +
                           " --model " + p("ma.h5") + " --model " + p("mb.h5") + " --weights 0.5,1,2";
  must(fuse + " --out " + p("f.h5"));
  std::filesystem::copy_file(p("f.h5"), p("f1.h5"));
  must(fuse + " --out " + p("f.h5"));
  EXPECT_TRUE(test::sameBytes(p("f.h5"), p("f1.h5")));
  const auto f = readPredictions(p("f.h5"));
  EXPECT_EQ(f.predictions.score_kind, "calibrated");
  EXPECT_EQ(f.classifier, "fuse");
  for (std::size_t i = 0; i < f.predictions.scores.rows; ++i) {
    double sum = 0;
    for (std::size_t c = 0; c < f.predictions.scores.cols; ++c) sum += f.predictions.scores.row(i)[c];
    EXPECT_NEAR(sum, 1.0, 1e-5) << i;
  }
  const Json& prov = f.prov.params;
  ASSERT_TRUE(prov.contains("weights")) << prov.dump();
  EXPECT_EQ(prov["weights"].size(), 2u);
  EXPECT_NEAR(prov["weights"][0].get<double>() + prov["weights"][1].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(prov["table"].size(), 3u);
  EXPECT_EQ(f.prov.inputs.size(), 4u);
  // score reads it like classify's output
  must(bin("score") + " --predictions " + p("f.h5") + " --out-dir " + p("report"));
  EXPECT_TRUE(std::filesystem::exists(p("report/report.json")));

  // bad inputs: models in the other order, one pair only, a missing file, smoothed scores
  expectFails(run(bin("fuse") + " --predictions " + p("pa.h5") + " --predictions " + p("pb.h5") + " --model " +
                  p("mb.h5") + " --model " + p("ma.h5") + " --out " + p("bad.h5") + " 2>&1"),
              "pa.h5", "was not made with the model");
  expectFails(run(bin("fuse") + " --predictions " + p("pa.h5") + " --model " + p("ma.h5") + " --out " + p("bad.h5") +
                  " 2>&1"),
              "fuse", "at least 2");
  expectFails(run(bin("fuse") + " --predictions " + p("pa.h5") + " --predictions " + p("nope.h5") + " --model " +
                  p("ma.h5") + " --model " + p("mb.h5") + " --out " + p("bad.h5") + " 2>&1"),
              "nope.h5", "no such");
  must(bin("smooth") + " --predictions " + p("pb.h5") + " --model " + p("mb.h5") + " --method window --out " +
       p("sb.h5"));
  expectFails(run(bin("fuse") + " --predictions " + p("pa.h5") + " --predictions " + p("sb.h5") + " --model " +
                  p("ma.h5") + " --model " + p("mb.h5") + " --out " + p("bad.h5") + " 2>&1"),
              "sb.h5", "not calibrated");
  EXPECT_FALSE(std::filesystem::exists(p("bad.h5")));
}
