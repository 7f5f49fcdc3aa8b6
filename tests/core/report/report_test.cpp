// The score report: JSON fields, Markdown, SVG, errors, from a hand-made predictions artifact.
#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/hash.hpp"
#include "semloc/report.hpp"
#include "semloc/svgplot.hpp"
#include "test_support.hpp"

using semloc::Json;
using semloc::test::countOf;
using semloc::test::xmlProblem;

namespace {

// 3 classes; class 2 (TR) never predicted; 6 frames
semloc::PredictionArtifact artifact() {
  semloc::PredictionArtifact p;
  p.prov.stage = "classify";
  p.prov.version = "0.1.0";
  p.prov.params = {{"classifier", "svm"}, {"model", "m.h5"}};
  p.prov.inputs = Json::array({{{"path", "m.h5"}, {"xxh3_64", "00000000000000aa"}}});
  p.sequence = "seq1";
  p.classes.code = {"CR", "HA", "TR"};
  p.classes.name = {"Corridor", "Hall", "Technical Room"};
  p.frames.id = {"f0", "f1", "f2", "f3", "f4", "f5"};
  p.frames.cloud = {"a", "b", "c", "d", "e", "f"};
  p.frames.label = {0, 0, 0, 1, 1, 2};
  p.classifier = "svm";
  p.predictions.label = {0, 0, 1, 1, 1, 0};
  p.predictions.score_kind = "votes";
  p.predictions.scores.rows = 6;
  p.predictions.scores.cols = 3;
  p.predictions.scores.data.assign(18, 0.0f);
  return p;
}

const Json kRecord = {{"path", "dir/pred.h5"}, {"xxh3_64", "0123456789abcdef"}};

}  // namespace

TEST(Report, JsonFields) {
  const Json run = {{"detector", "harris3d"}, {"feature", "shot"}, {"k", 50}, {"classifier", "svm"}};
  const semloc::Report r = semloc::buildReport(artifact(), "dir/pred.h5", kRecord, "", run);
  const Json j = semloc::reportJson(r);
  EXPECT_EQ(j.at("semloc_report"), semloc::kReportFormat);
  EXPECT_EQ(j.at("n_frames"), 6);
  EXPECT_EQ(j.at("correct"), 4);
  EXPECT_NEAR(j.at("accuracy").get<double>(), 4.0 / 6.0, 1e-12);
  EXPECT_NEAR(j.at("balanced_accuracy").get<double>(), 5.0 / 9.0, 1e-12);
  EXPECT_NEAR(j.at("macro_f1").get<double>(), (2.0 / 3.0 + 0.8) / 3.0, 1e-12);
  EXPECT_NEAR(j.at("macro_precision").get<double>(), 2.0 / 3.0, 1e-12);
  EXPECT_EQ(j.at("classes"), Json({"CR", "HA", "TR"}));
  EXPECT_EQ(j.at("run"), run);
  EXPECT_NE(j.at("title").get<std::string>().find("harris3d"), std::string::npos);

  const Json& pc = j.at("per_class");
  ASSERT_EQ(pc.size(), 3u);
  EXPECT_EQ(pc[2].at("code"), "TR");
  EXPECT_EQ(pc[2].at("name"), "Technical Room");
  EXPECT_EQ(pc[2].at("support"), 1);
  EXPECT_TRUE(pc[2].at("precision").is_null());  // never predicted
  EXPECT_EQ(pc[2].at("recall").get<double>(), 0.0);
  EXPECT_EQ(pc[2].at("f1").get<double>(), 0.0);
  EXPECT_NEAR(pc[1].at("f1").get<double>(), 0.8, 1e-12);
  for (const char* key : {"code", "name", "precision", "recall", "f1", "support"})
    EXPECT_TRUE(pc[0].contains(key)) << key;

  EXPECT_EQ(j.at("confusion"), Json::parse("[[2,1,0],[0,2,0],[1,0,0]]"));
  EXPECT_NEAR(j.at("confusion_normalized")[0][1].get<double>(), 1.0 / 3.0, 1e-12);
  EXPECT_EQ(j.at("confusion_normalized")[2][0].get<double>(), 1.0);

  const Json& pv = j.at("provenance");
  EXPECT_EQ(pv.at("predictions"), kRecord);
  EXPECT_EQ(pv.at("params").at("model"), "m.h5");
  EXPECT_EQ(pv.at("classifier"), "svm");
  EXPECT_EQ(pv.at("sequence"), "seq1");
  EXPECT_EQ(pv.at("inputs")[0].at("xxh3_64"), "00000000000000aa");
  EXPECT_TRUE(j.at("definitions").contains("balanced_accuracy"));
}

TEST(Report, NullRowsForClassesAbsentFromTruth) {
  auto p = artifact();
  p.classes.code.push_back("WH");
  p.classes.name.push_back("Warehouse");
  p.predictions.scores.cols = 4;
  p.predictions.scores.data.assign(24, 0.0f);
  const Json j = semloc::reportJson(semloc::buildReport(p, "x.h5", kRecord, "T", nullptr));
  EXPECT_TRUE(j.at("run").is_null());
  EXPECT_EQ(j.at("title"), "T");
  const Json& wh = j.at("per_class")[3];
  EXPECT_TRUE(wh.at("precision").is_null());
  EXPECT_TRUE(wh.at("recall").is_null());
  EXPECT_TRUE(wh.at("f1").is_null());
  for (const auto& v : j.at("confusion_normalized")[3]) EXPECT_TRUE(v.is_null());
  // WH is left out of the averages: same values as with 3 classes
  EXPECT_NEAR(j.at("balanced_accuracy").get<double>(), 5.0 / 9.0, 1e-12);
  EXPECT_NEAR(j.at("macro_f1").get<double>(), (2.0 / 3.0 + 0.8) / 3.0, 1e-12);
}

TEST(Report, Markdown) {
  const semloc::Report r = semloc::buildReport(artifact(), "dir/pred.h5", kRecord, "My title", nullptr);
  const std::string md = semloc::reportMarkdown(r);
  EXPECT_EQ(md.rfind("# My title\n", 0), 0u);
  EXPECT_NE(md.find("| Class | Name | Support | Predicted | Precision | Recall | F1 |"), std::string::npos);
  // TR row: precision undefined -> en dash
  EXPECT_NE(md.find("| TR | Technical Room | 1 | 0 | \xE2\x80\x93 | 0.0000 | 0.0000 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| HA | Hall | 2 | 3 | 0.6667 | 1.0000 | 0.8000 |"), std::string::npos) << md;
  EXPECT_NE(md.find("0.6667 (4/6)"), std::string::npos);
  EXPECT_NE(md.find("| CR | **2** | 1 | 0 | 3 |"), std::string::npos) << md;
  EXPECT_NE(md.find("0123456789abcdef"), std::string::npos);
}

TEST(Report, ConfusionSvg) {
  auto p = artifact();
  p.classes.name[0] = "Corridor <&> \"x\"";  // escaping
  const semloc::Report r = semloc::buildReport(p, "dir/pred.h5", kRecord, "A & B <test>", nullptr);
  const std::string svg = semloc::confusionSvg(r);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(xmlProblem(svg), "") << svg;
  EXPECT_NE(svg.find("A &amp; B &lt;test&gt;"), std::string::npos);
  EXPECT_NE(svg.find("accuracy 0.667"), std::string::npos);
  EXPECT_NE(svg.find(">TR</text>"), std::string::npos);
  // 9 cells inside the cells group, each with its count
  const auto g0 = svg.find("<g id=\"cells\">"), g1 = svg.find("</g>", g0);
  ASSERT_NE(g0, std::string::npos);
  EXPECT_EQ(countOf(svg.substr(g0, g1 - g0), "<rect"), 9u);
  EXPECT_NE(svg.find(">67%</text>"), std::string::npos);   // CR->CR 2/3
  EXPECT_NE(svg.find(">100%</text>"), std::string::npos);  // HA->HA and TR->CR
}

TEST(Report, UnlabeledFrameIsAnError) {
  auto p = artifact();
  p.frames.label[4] = -1;
  try {
    semloc::buildReport(p, "dir/pred.h5", kRecord, "", nullptr);
    FAIL() << "no throw";
  } catch (const semloc::Error& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("dir/pred.h5"), std::string::npos) << w;
    EXPECT_NE(w.find("unlabeled"), std::string::npos) << w;
    EXPECT_NE(w.find("f4"), std::string::npos) << w;
  }
}

TEST(Report, BadPredictedLabelNamesFile) {
  auto p = artifact();
  p.predictions.label[1] = 3;
  try {
    semloc::buildReport(p, "dir/pred.h5", kRecord, "", nullptr);
    FAIL() << "no throw";
  } catch (const semloc::Error& e) {
    EXPECT_NE(std::string(e.what()).find("dir/pred.h5"), std::string::npos) << e.what();
  }
}

TEST(Svg, NumbersAndEscapes) {
  EXPECT_EQ(semloc::fmtNum(-0.001, 2), "0.00");
  EXPECT_EQ(semloc::fmtNum(1.005, 1), "1.0");
  EXPECT_EQ(semloc::xmlEscape("a<b>&\"'"), "a&lt;b&gt;&amp;&quot;&apos;");
  EXPECT_EQ(semloc::heatColour(0.0), "#ffffff");
  EXPECT_EQ(semloc::heatColour(1.0), "#08306b");
  semloc::Svg s(10, 10);
  s.beginGroup("g");
  EXPECT_THROW(s.str(), semloc::Error);
  s.endGroup();
  EXPECT_EQ(xmlProblem(s.str()), "");
}

// ------------------------------------------------------------ the score executable
namespace {
using semloc::test::bin;
using semloc::test::readText;
using semloc::test::run;
using semloc::test::TempDir;
namespace fs = std::filesystem;

std::string scoreCmd(const std::string& pred, const std::string& out, const std::string& extra = "") {
  return bin("score") + " --predictions '" + pred + "' --out-dir '" + out + "' " + extra;
}
}  // namespace

TEST(ScoreStage, WritesReportFromPredictionsFile) {
  TempDir tmp("score");
  const std::string pred = tmp / "pred.h5";
  semloc::writePredictions(pred, artifact());
  const std::string out = tmp / "out";
  const auto res = run(scoreCmd(pred, out,
                                "--run-info '{\"detector\":\"harris3d\",\"feature\":\"shot\",\"k\":50,"
                                "\"classifier\":\"svm\"}'"));
  ASSERT_EQ(res.exit_code, 0) << res.output;
  // stdout: one line with the accuracy and where the report is (make prints the report itself)
  EXPECT_NE(res.output.find("score: accuracy 0.6667"), std::string::npos) << res.output;
  EXPECT_NE(readText(out + "/report.md").find("| HA | Hall | 2 | 3 | 0.6667 | 1.0000 | 0.8000 |"), std::string::npos);

  const Json j = Json::parse(readText(out + "/report.json"));
  EXPECT_NEAR(j.at("accuracy").get<double>(), 4.0 / 6.0, 1e-12);
  EXPECT_NEAR(j.at("balanced_accuracy").get<double>(), 5.0 / 9.0, 1e-12);
  EXPECT_EQ(j.at("n_frames"), 6);
  EXPECT_EQ(j.at("run").at("k"), 50);
  EXPECT_EQ(j.at("run").at("feature"), "shot");
  EXPECT_TRUE(j.at("per_class")[2].at("precision").is_null());
  const Json& pv = j.at("provenance");
  EXPECT_EQ(pv.at("predictions").at("path"), pred);
  EXPECT_EQ(pv.at("predictions").at("xxh3_64"), semloc::hashFile(pred));
  EXPECT_EQ(pv.at("params").at("model"), "m.h5");
  EXPECT_EQ(pv.at("stage"), "classify");
  EXPECT_EQ(readText(out + "/report.md").rfind("# Scores: detector = harris3d", 0), 0u);
  const std::string svg = readText(out + "/confusion.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_EQ(xmlProblem(svg), "");
  // no temporary files left behind: report.md, report.json, confusion.svg, timeline.svg
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(out)) { (void)e; ++files; }
  EXPECT_EQ(files, 4u);
  EXPECT_EQ(xmlProblem(readText(out + "/timeline.svg")), "");

  // same input, same bytes; --title is used
  const std::string out2 = tmp / "out2";
  ASSERT_EQ(run(scoreCmd(pred, out2, "--title 'Seq 1'")).exit_code, 0);
  const Json j2 = Json::parse(readText(out2 + "/report.json"));
  EXPECT_EQ(j2.at("title"), "Seq 1");
  EXPECT_TRUE(j2.at("run").is_null());
  const std::string out3 = tmp / "out3";
  ASSERT_EQ(run(scoreCmd(pred, out3, "--title 'Seq 1'")).exit_code, 0);
  for (const char* f : {"/report.json", "/report.md", "/confusion.svg"})
    EXPECT_TRUE(semloc::test::sameBytes(out2 + f, out3 + f)) << f;
}

TEST(ScoreStage, ErrorsNameTheFile) {
  TempDir tmp("score_err");
  const std::string out = tmp / "out";
  {  // missing file
    const auto res = run(scoreCmd(tmp / "nope.h5", out));
    EXPECT_NE(res.exit_code, 0);
    EXPECT_NE(res.output.find("nope.h5"), std::string::npos) << res.output;
  }
  {  // wrong artifact kind
    semloc::HistogramSet h;
    const auto a = artifact();
    static_cast<semloc::SequenceHeader&>(h) = a;
    h.prov.stage = "encode";
    h.encoding = "bow";
    h.detector = "harris3d";
    h.feature = "shot";
    h.histograms.rows = 6;
    h.histograms.cols = 2;
    h.histograms.data.assign(12, 0.5f);
    h.descriptors.assign(6, 1);
    const std::string hist = tmp / "hist.h5";
    semloc::writeHistograms(hist, h);
    const auto res = run(scoreCmd(hist, out));
    EXPECT_NE(res.exit_code, 0);
    EXPECT_NE(res.output.find("hist.h5"), std::string::npos) << res.output;
    EXPECT_NE(res.output.find("histograms"), std::string::npos) << res.output;
  }
  {  // not HDF5 at all
    const std::string txt = tmp / "text.h5";
    semloc::test::writeText(txt, "hello\n");
    const auto res = run(scoreCmd(txt, out));
    EXPECT_NE(res.exit_code, 0);
    EXPECT_NE(res.output.find("text.h5"), std::string::npos) << res.output;
  }
  {  // unlabeled frame
    auto p = artifact();
    p.frames.label[3] = -1;
    const std::string pred = tmp / "unlabeled.h5";
    semloc::writePredictions(pred, p);
    const auto res = run(scoreCmd(pred, out));
    EXPECT_NE(res.exit_code, 0);
    EXPECT_NE(res.output.find("unlabeled.h5"), std::string::npos) << res.output;
    EXPECT_NE(res.output.find("unlabeled (label -1)"), std::string::npos) << res.output;
  }
  {  // --run-info that is not a JSON object
    const std::string pred = tmp / "ok.h5";
    semloc::writePredictions(pred, artifact());
    EXPECT_NE(run(scoreCmd(pred, out, "--run-info '{bad'")).exit_code, 0);
    const auto res = run(scoreCmd(pred, out, "--run-info '[1,2]'"));
    EXPECT_NE(res.exit_code, 0);
    EXPECT_NE(res.output.find("--run-info"), std::string::npos) << res.output;
  }
  EXPECT_FALSE(fs::exists(out + "/report.json"));
}
