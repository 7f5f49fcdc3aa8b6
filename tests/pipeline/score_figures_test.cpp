// score's figures from the executable: --raw-predictions (the timeline's
// unsmoothed row) and --train-histograms (words.svg), and their errors: the
// file named, a non-zero exit, no report.json.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semloc/schema.hpp"
#include "test_support.hpp"

using namespace semloc::test;
using Json = nlohmann::json;

namespace {

semloc::ClassList classes() {
  semloc::ClassList c;
  c.code = {"CR", "HA", "TR"};
  c.name = {"Corridor", "Hall", "Technical Room"};
  return c;
}

semloc::PredictionArtifact predictions(const std::vector<std::int32_t>& predicted, const std::string& stage) {
  semloc::PredictionArtifact p;
  p.prov.stage = stage;
  p.sequence = "test";
  p.classes = classes();
  p.frames.label = {0, 0, 0, 1, 1, 2, 2, 2, 0, 0};
  for (std::size_t i = 0; i < 10; ++i) {
    p.frames.id.push_back("t" + std::to_string(i));
    p.frames.cloud.push_back("t" + std::to_string(i) + ".pcd");
  }
  p.classifier = "svm";
  p.predictions.label = predicted;
  p.predictions.score_kind = "probability";
  p.predictions.scores.rows = 10;
  p.predictions.scores.cols = 3;
  p.predictions.scores.data.assign(30, 1.0f / 3);
  return p;
}

semloc::HistogramSet histograms(const semloc::ClassList& c) {
  semloc::HistogramSet h;
  h.prov.stage = "encode";
  h.sequence = "train";
  h.classes = c;
  h.encoding = "bow";
  h.detector = "us";
  h.feature = "fpfh";
  h.frames.label = {0, 0, 1, 1, 2, 2};
  for (std::size_t i = 0; i < 6; ++i) {
    h.frames.id.push_back("r" + std::to_string(i));
    h.frames.cloud.push_back("r" + std::to_string(i) + ".pcd");
  }
  h.histograms.rows = 6, h.histograms.cols = 4;
  h.histograms.data = {0.7f, 0.1f, 0.1f, 0.1f, 0.6f, 0.2f, 0.1f, 0.1f, 0.1f, 0.6f, 0.2f, 0.1f,
                       0.2f, 0.5f, 0.2f, 0.1f, 0.1f, 0.1f, 0.2f, 0.6f, 0.2f, 0.1f, 0.1f, 0.6f};
  h.descriptors.assign(6, 20);
  return h;
}

class ScoreFigures : public ::testing::Test {
 protected:
  void SetUp() override {
    semloc::writePredictions(d_ / "raw.h5", predictions({0, 1, 0, 1, 0, 2, 2, 1, 1, 0}, "classify"));
    semloc::writePredictions(d_ / "smoothed.h5", predictions({0, 0, 0, 1, 1, 2, 2, 2, 2, 0}, "smooth"));
    semloc::writeHistograms(d_ / "h.h5", histograms(classes()));
  }
  std::string score(const std::string& args) const {
    return bin("score") + " --predictions " + (d_ / "smoothed.h5") + " --out-dir " + (d_ / "r") + " " + args;
  }
  void expectRefused(const std::string& args, const std::string& file, const std::string& what) const {
    const auto r = run(score(args));
    EXPECT_NE(r.exit_code, 0) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(file), std::string::npos) << "names " << file << ":\n" << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d_.path() / "r/report.json")) << args;
  }
  TempDir d_{"score-figures"};
};

}  // namespace

TEST_F(ScoreFigures, WritesTheTimelineAndTheWordsAndListsThem) {
  auto r = run(score("--raw-predictions " + (d_ / "raw.h5") + " --train-histograms " + (d_ / "h.h5")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--raw-predictions = " + (d_ / "raw.h5")), std::string::npos) << "echoed\n" << r.output;
  EXPECT_NE(r.output.find("(report.json, confusion.svg, timeline.svg, words.svg beside it)"), std::string::npos)
      << r.output;
  const Json j = Json::parse(readText(d_ / "r/report.json"));
  EXPECT_EQ(j.at("figures"), Json({"confusion.svg", "timeline.svg", "words.svg"}));
  EXPECT_EQ(j.at("timeline").at("raw_predictions").at("path"), d_ / "raw.h5");
  EXPECT_EQ(j.at("timeline").at("raw_errors"), 4);
  EXPECT_EQ(j.at("timeline").at("errors"), 1);
  EXPECT_EQ(j.at("separating_words").at("histograms").at("path"), d_ / "h.h5");
  EXPECT_EQ(j.at("separating_words").at("dims"), 4);
  const std::string tl = readText(d_ / "r/timeline.svg");
  EXPECT_EQ(xmlProblem(tl), "");
  for (const char* g : {"truth", "classifier", "classifier-errors", "smoothed", "smoothed-errors"})
    EXPECT_NE(tl.find(std::string("<g id=\"") + g + "\">"), std::string::npos) << g;
  EXPECT_EQ(xmlProblem(readText(d_ / "r/words.svg")), "");
  const std::string md = readText(d_ / "r/report.md");
  EXPECT_NE(md.find("![timeline](timeline.svg)"), std::string::npos);
  EXPECT_NE(md.find("![words per room](words.svg)"), std::string::npos);
  // the same inputs: the same bytes
  const std::string words = readText(d_ / "r/words.svg");
  ASSERT_EQ(run(score("--raw-predictions " + (d_ / "raw.h5") + " --train-histograms " + (d_ / "h.h5"))).exit_code, 0);
  EXPECT_EQ(readText(d_ / "r/timeline.svg"), tl);
  EXPECT_EQ(readText(d_ / "r/words.svg"), words);
  // without the options: the timeline alone, no smoothed row, and no words.svg left over
  r = run(score(""));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(Json::parse(readText(d_ / "r/report.json")).at("figures"), Json({"confusion.svg", "timeline.svg"}));
  EXPECT_EQ(readText(d_ / "r/timeline.svg").find("<g id=\"smoothed\">"), std::string::npos);
  EXPECT_FALSE(fs::exists(d_.path() / "r/words.svg"));
}

TEST_F(ScoreFigures, RefusesRawPredictionsOrHistogramsThatDoNotMatch) {
  expectRefused("--raw-predictions " + (d_ / "none.h5"), d_ / "none.h5", "no such predictions file");
  expectRefused("--train-histograms " + (d_ / "none.h5"), d_ / "none.h5", "no such histograms file");
  // another walk: other frames
  auto other = predictions({0, 1, 0, 1, 0, 2, 2, 1, 1, 0}, "classify");
  other.frames.id[3] = "elsewhere";
  semloc::writePredictions(d_ / "other.h5", other);
  expectRefused("--raw-predictions " + (d_ / "other.h5"), d_ / "other.h5", "frame 3 is 'elsewhere'");
  other = predictions({0, 1, 0, 1, 0, 2, 2, 1, 1, 0}, "classify");
  other.frames = other.frames.slice(0, 8);
  other.predictions.label.resize(8);
  other.predictions.scores.rows = 8;
  other.predictions.scores.data.resize(24);
  semloc::writePredictions(d_ / "short.h5", other);
  expectRefused("--raw-predictions " + (d_ / "short.h5"), d_ / "short.h5", "have 8 frames, the scored predictions 10");
  // the histograms are not predictions, the predictions are not histograms
  expectRefused("--raw-predictions " + (d_ / "h.h5"), d_ / "h.h5", "expected 'predictions'");
  expectRefused("--train-histograms " + (d_ / "raw.h5"), d_ / "raw.h5", "expected 'histograms'");
  // histograms of another class list
  semloc::ClassList c = classes();
  c.code = {"CR", "HA", "XX"};
  semloc::writeHistograms(d_ / "h-other.h5", histograms(c));
  expectRefused("--train-histograms " + (d_ / "h-other.h5"), d_ / "h-other.h5",
                "its classes (CR HA XX) are not those of the scored predictions (CR HA TR)");
}
