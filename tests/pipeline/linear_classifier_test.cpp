// The linear classifier (liblinear) through the real Makefile and executables
// on a tiny synthetic building: `make CLS=linear` trains a calibrated model,
// classify, smooth and localize take it, train writes the same bytes with 1
// and 2 threads and run after run, and the svm's intersection kernel goes the
// same way (CLS=svm with TRAIN_OPTS_svm).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>

#include "semloc/model.hpp"
#include "semloc/schema.hpp"
#include "test_support.hpp"

using namespace semloc::test;
using Json = nlohmann::json;

namespace {

const char* kDemo = "--width 96 --height 72 --frames 40 --seed 5";
const std::string kRun = "work/runs/demo/us/fpfh/dict-train-k12/";

std::vector<Json> jsonLines(const std::string& out) {
  std::vector<Json> v;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("{\"", 0) == 0) v.push_back(Json::parse(line));
  return v;
}

void expectCalibrated(const semloc::PredictionArtifact& p) {
  EXPECT_EQ(p.predictions.score_kind, "calibrated");
  for (std::size_t r = 0; r < p.predictions.scores.rows; ++r) {
    double sum = 0.0;
    for (std::size_t c = 0; c < p.predictions.scores.cols; ++c) sum += p.predictions.scores.row(r)[c];
    EXPECT_NEAR(sum, 1.0, 1e-5) << r;
  }
}

}  // namespace

TEST(LinearPipeline, MakeClsLinearCalibratesAndSmoothAndLocalizeTakeIt) {
  TempDir d("semloc-linear");
  auto r = run(makePipeline(d, kDemo, "DICT=12 CLS=linear SMOOTH=hmm THREADS=1"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string dir = kRun + "linear/";
  const auto m = semloc::readModel(d / (dir + "model.h5"));
  EXPECT_EQ(m.info.classifier, "linear");
  EXPECT_EQ(m.info.fit_info["solver"], "l2r_l2loss_svc_dual");
  EXPECT_TRUE(m.info.fit_info.contains("cv"));
  ASSERT_TRUE(m.info.calibration.has_value());
  EXPECT_EQ(m.info.calibration->raw_kind, "decision");
  EXPECT_GE(m.info.calibration->folds, 2);
  EXPECT_TRUE(m.info.calibration->fit.fitted);
  EXPECT_GT(m.info.calibration->fit.temperature, 0.0);

  const auto p = semloc::readPredictions(d / (dir + "predictions-test.h5"));
  EXPECT_EQ(p.classifier, "linear");
  expectCalibrated(p);
  const auto s = semloc::readPredictions(d / (dir + "smooth-hmm/predictions-test.h5"));
  ASSERT_EQ(s.frames.size(), p.frames.size());
  const Json j = Json::parse(readText(d / (dir + "smooth-hmm/report-test/report.json")));
  EXPECT_EQ(j["run"]["classifier"], "linear");
  EXPECT_EQ(j["run"]["smooth"], "hmm");
  // the smoothed run's timeline shows the classifier's labels above the smoothed ones
  EXPECT_EQ(j["timeline"]["raw_predictions"]["path"], dir + "predictions-test.h5");
  EXPECT_EQ(j["figures"].size(), 3u);
  EXPECT_NE(readText(d / (dir + "smooth-hmm/report-test/timeline.svg")).find("<g id=\"smoothed\">"), std::string::npos);

  // localize, frame by frame, gives the batch's smoothed answers
  std::string frames;
  for (const auto& f : s.frames.cloud) frames += " " + f;
  auto loc = run("cd " + d.path().string() + " && " + bin("localize") + " --model " + dir + "model.h5 --smooth hmm" +
                 frames);
  ASSERT_EQ(loc.exit_code, 0) << loc.output;
  const auto lines = jsonLines(loc.output);
  ASSERT_EQ(lines.size(), s.frames.size()) << loc.output;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const Json& raw = lines[i];
    const Json& sm = lines[i].at("smoothed");
    EXPECT_EQ(raw["label"].get<int>(), p.predictions.label[i]) << i;
    EXPECT_EQ(sm["label"].get<int>(), s.predictions.label[i]) << i;
    for (std::size_t c = 0; c < s.classes.size(); ++c) {
      EXPECT_EQ(raw["scores"][p.classes.code[c]].get<float>(), p.predictions.scores.row(i)[c]) << i;
      EXPECT_EQ(sm["scores"][s.classes.code[c]].get<float>(), s.predictions.scores.row(i)[c]) << i;
    }
  }

  // train again, with 2 threads, then again: the same bytes as Make's (1 thread)
  for (const char* threads : {"2", "2", "1"}) {
    auto t = run("cd " + d.path().string() + " && " + bin("train") + " --threads " + threads + " --histograms " +
                 kRun + "histograms-train.h5 --classifier linear --seed 1 --out again.h5");
    ASSERT_EQ(t.exit_code, 0) << t.output;
    EXPECT_TRUE(sameBytes(d / "again.h5", d / (dir + "model.h5"))) << threads << " threads";
  }
  // another seed is another liblinear row order: another file
  auto t = run("cd " + d.path().string() + " && " + bin("train") + " --histograms " + kRun +
               "histograms-train.h5 --classifier linear --seed 2 --out seed2.h5");
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_FALSE(sameBytes(d / "seed2.h5", d / (dir + "model.h5")));

  // the svm with the intersection kernel on the same histograms: calibrated too, and it refuses nothing here
  auto svm = run(makePipeline(d, kDemo, "DICT=12 CLS=svm TRAIN_OPTS_svm='--param kernel=intersection' THREADS=1"));
  ASSERT_EQ(svm.exit_code, 0) << svm.output;
  const auto ms = semloc::readModel(d / (kRun + "svm/model.h5"));
  EXPECT_EQ(ms.info.classifier_params["kernel"], "intersection");
  EXPECT_EQ(ms.info.fit_info["kernel"], "intersection");
  expectCalibrated(semloc::readPredictions(d / (kRun + "svm/predictions-test.h5")));
  auto bad = run("cd " + d.path().string() + " && " + bin("train") + " --histograms " + kRun +
                 "histograms-train.h5 --classifier linear --param solver=newton --out bad.h5");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("solver 'newton' is not one of"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(d / "bad.h5"));
}
