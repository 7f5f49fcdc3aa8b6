// The report's timeline and words per room (semloc/figures.hpp): run-length
// segments, error marks, the smoothed row, the F statistic against
// scikit-learn's f_classif, the heat map's scaling, and the report's keys.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <random>
#include <regex>
#include <set>
#include <sstream>

#include "semloc/error.hpp"
#include "semloc/figures.hpp"
#include "semloc/report.hpp"
#include "semloc/svgplot.hpp"
#include "test_support.hpp"

using semloc::Json;
using semloc::Segment;
using namespace semloc::test;

namespace {

/// The text of <g id="id"> ... </g> in an SVG ("" when absent).
std::string group(const std::string& svg, const std::string& id) {
  const std::string open = "<g id=\"" + id + "\">";
  const auto a = svg.find(open);
  if (a == std::string::npos) return "";
  const auto b = svg.find("</g>", a);
  return svg.substr(a + open.size(), b - a - open.size());
}

struct Rect {
  double x, w;
  std::string fill, frames;
};

std::vector<Rect> rects(const std::string& text) {
  std::vector<Rect> out;
  static const std::regex re(
      R"re(<rect x="([-0-9.]+)" y="[-0-9.]+" width="([-0-9.]+)" height="[-0-9.]+" fill="([^"]+)"(?: data-frames="([0-9:]+)")?)re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    out.push_back({std::stod((*it)[1]), std::stod((*it)[2]), (*it)[3], (*it)[4]});
  return out;
}

/// The frames the rects of a group cover, from their data-frames="b:e".
std::vector<std::size_t> framesOf(const std::vector<Rect>& rs) {
  std::vector<std::size_t> f;
  for (const auto& r : rs) {
    if (r.frames.empty()) continue;
    const auto colon = r.frames.find(':');
    for (std::size_t i = std::stoul(r.frames.substr(0, colon)); i < std::stoul(r.frames.substr(colon + 1)); ++i)
      f.push_back(i);
  }
  return f;
}

semloc::TimelineInput walk() {
  semloc::TimelineInput t;
  t.title = "walk";
  t.classes.code = {"CR", "HA", "TR"};
  t.classes.name = {"Corridor", "Hall", "Technical Room"};
  t.frames.label = {0, 0, 0, 1, 1, 2, 2, 2, 0, 0};
  for (std::size_t i = 0; i < t.frames.label.size(); ++i) {
    t.frames.id.push_back("f" + std::to_string(i));
    t.frames.cloud.push_back("c" + std::to_string(i));
  }
  t.predicted = {0, 1, 0, 1, 0, 2, 2, 1, 1, 0};
  return t;
}

}  // namespace

TEST(Timeline, RunLengthsOfACraftedSequence) {
  using V = std::vector<Segment>;
  EXPECT_EQ(semloc::runLengths({0, 0, 1, 1, 1, 0, 2, 2}), (V{{0, 2, 0}, {2, 5, 1}, {5, 6, 0}, {6, 8, 2}}));
  EXPECT_EQ(semloc::runLengths({3}), (V{{0, 1, 3}}));
  EXPECT_TRUE(semloc::runLengths({}).empty());
  EXPECT_EQ(semloc::errorRuns({0, 0, 1, 1, 1, 0, 2, 2}, {0, 1, 1, 0, 0, 0, 2, 1}), (V{{1, 2, 1}, {3, 5, 1}, {7, 8, 1}}));
  EXPECT_TRUE(semloc::errorRuns({1, 2}, {1, 2}).empty());
  EXPECT_FALSE(errorOf([] { semloc::errorRuns({1, 2}, {1}); }).empty());
}

TEST(Timeline, OneRectPerRunAndErrorsExactlyWherePredictionDiffers) {
  const auto t = walk();
  const std::string svg = semloc::timelineSvg(t);
  EXPECT_EQ(xmlProblem(svg), "");
  // truth: runs 0..3 CR, 3..5 HA, 5..8 TR, 8..10 CR, coloured by class
  const auto truth = rects(group(svg, "truth"));
  ASSERT_EQ(truth.size(), 4u) << svg;
  EXPECT_EQ(truth[0].frames, "0:3");
  EXPECT_EQ(truth[1].frames, "3:5");
  EXPECT_EQ(truth[2].frames, "5:8");
  EXPECT_EQ(truth[3].frames, "8:10");
  EXPECT_EQ(truth[1].fill, semloc::paletteColour(1));
  EXPECT_EQ(truth[2].fill, semloc::paletteColour(2));
  // x is the frame index: the frames are all the same width, the rects tile the strip
  EXPECT_NEAR(truth[0].w / 3, truth[1].w / 2, 0.02);
  EXPECT_NEAR(truth[0].x + truth[0].w, truth[1].x, 0.011);
  // the classifier's row: one rect per run of its predictions
  const auto cls = rects(group(svg, "classifier"));
  EXPECT_EQ(cls.size(), semloc::runLengths(t.predicted).size());
  // errors: frames 1, 4, 7, 8 (and a grey background without data-frames)
  const auto err = rects(group(svg, "classifier-errors"));
  std::vector<std::size_t> want;
  for (std::size_t i = 0; i < t.predicted.size(); ++i)
    if (t.predicted[i] != t.frames.label[i]) want.push_back(i);
  EXPECT_EQ(framesOf(err), want);
  EXPECT_EQ(want, (std::vector<std::size_t>{1, 4, 7, 8}));
  EXPECT_EQ(err.size(), 1u + 3u) << "background + runs {1}, {4}, {7, 8}";
  // a dashed line at each of the 3 room changes; no smoothed row without the raw predictions
  EXPECT_EQ(countOf(group(svg, "room-changes"), "<line"), 3u);
  EXPECT_EQ(svg.find("id=\"smoothed\""), std::string::npos);
  EXPECT_EQ(svg.find("id=\"smoothed-errors\""), std::string::npos);
  // the legend names every class in its colour
  const std::string legend = group(svg, "legend");
  for (std::size_t c = 0; c < 3; ++c) {
    EXPECT_NE(legend.find(t.classes.code[c] + " " + t.classes.name[c]), std::string::npos);
    EXPECT_NE(legend.find(semloc::paletteColour(c)), std::string::npos);
  }
  EXPECT_NE(svg.find("4 errors"), std::string::npos) << svg;
}

TEST(Timeline, SmoothedRowOnlyWithTheRawPredictions) {
  auto t = walk();
  const std::vector<std::int32_t> raw = t.predicted;
  t.predicted = {0, 0, 0, 1, 1, 2, 2, 2, 2, 0};  // the smoothed labels: one error, frame 8
  t.raw = raw;
  t.smoothing = "hmm";
  const std::string svg = semloc::timelineSvg(t);
  EXPECT_EQ(xmlProblem(svg), "");
  // classifier row and its errors: the raw predictions
  EXPECT_EQ(framesOf(rects(group(svg, "classifier-errors"))), (std::vector<std::size_t>{1, 4, 7, 8}));
  EXPECT_EQ(rects(group(svg, "classifier")).size(), semloc::runLengths(raw).size());
  // smoothed row and its errors: the scored ones
  const auto sm = rects(group(svg, "smoothed"));
  ASSERT_EQ(sm.size(), 4u);  // 0:3 CR, 3:5 HA, 5:9 TR, 9:10 CR
  EXPECT_EQ(sm[2].frames, "5:9");
  EXPECT_EQ(framesOf(rects(group(svg, "smoothed-errors"))), (std::vector<std::size_t>{8}));
  EXPECT_NE(svg.find("smoothed (hmm)"), std::string::npos);
}

TEST(Timeline, SecondsWhenEveryFrameHasATimestamp) {
  auto t = walk();
  t.frames.timestamp = {10, 11, 12, 13, 14, 16, 18, 20, 21, 22};  // frames 4..7 last 2 s
  EXPECT_EQ(semloc::timelineAxis(t.frames), "time");
  const std::string svg = semloc::timelineSvg(t);
  EXPECT_NE(svg.find("time since the first frame (s)"), std::string::npos);
  const auto truth = rects(group(svg, "truth"));
  ASSERT_EQ(truth.size(), 4u);
  // 0..3 spans 3 s, 3..5 (frames at 13, 14, the next at 16) 3 s, 5..8 (16 -> 21) 5 s, 8..10: 21, 22 + a median 1 s
  EXPECT_NEAR(truth[0].w, truth[1].w, 0.02);
  EXPECT_NEAR(truth[2].w / truth[0].w, 5.0 / 3.0, 0.01);
  EXPECT_NEAR(truth[3].w / truth[0].w, 2.0 / 3.0, 0.01);
  auto f = t.frames;
  f.timestamp[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(semloc::timelineAxis(f), "frame") << "a frame without a timestamp";
  f.timestamp[4] = 9;
  EXPECT_EQ(semloc::timelineAxis(f), "frame") << "timestamps going back";
  f.timestamp.clear();
  EXPECT_EQ(semloc::timelineAxis(f), "frame");
  const std::string by_frame = semloc::timelineSvg(walk());
  EXPECT_NE(by_frame.find("frame (test sequence order)"), std::string::npos);
}

TEST(Timeline, LongWalkStaysSmall) {
  // 4,579 frames in rooms of ~50: the size follows the runs, not the frames
  semloc::TimelineInput t = walk();
  t.frames = {};
  t.predicted.clear();
  for (std::size_t i = 0; i < 4579; ++i) {
    t.frames.id.push_back("f" + std::to_string(i));
    t.frames.cloud.push_back("c");
    t.frames.label.push_back(static_cast<std::int32_t>((i / 50) % 3));
    t.predicted.push_back(i % 97 == 0 ? 0 : t.frames.label.back());
  }
  const std::string svg = semloc::timelineSvg(t);
  EXPECT_EQ(rects(group(svg, "truth")).size(), 92u);
  EXPECT_LT(svg.size(), 60000u) << svg.size();
  std::cout << "timeline.svg of a 4,579-frame walk in 92 rooms: " << svg.size() << " bytes\n";
}

TEST(Timeline, RefusesLabelsOutsideTheClasses) {
  auto t = walk();
  t.predicted[2] = 3;
  EXPECT_NE(errorOf([&] { semloc::timelineSvg(t); }).find("frame 2"), std::string::npos);
  t = walk();
  t.raw = std::vector<std::int32_t>{0, 1};
  EXPECT_NE(errorOf([&] { semloc::timelineSvg(t); }).find("2 unsmoothed labels for 10 frames"), std::string::npos);
}

// ------------------------------------------------------------------ words

namespace {

/// 70 frames x 12 dimensions, 5 classes of which class 3 has no frames, some
/// frames unlabeled (-1); column 0 all zero, column 5 constant 0.25.
struct Data {
  semloc::Matrix h;
  std::vector<std::int32_t> labels;
};

Data randomData() {
  Data d;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  d.h.rows = 70;
  d.h.cols = 12;
  d.h.data.resize(70 * 12);
  for (std::size_t i = 0; i < 70; ++i) {
    const std::int32_t c = i % 9 == 8 ? -1 : std::array<std::int32_t, 4>{0, 1, 2, 4}[i % 4];
    d.labels.push_back(c);
    for (std::size_t j = 0; j < 12; ++j) {
      float v = u(rng);
      if (j == 0) v = 0.0f;
      if (j == 5) v = 0.25f;
      if (j == 3 && c >= 0) v += 0.8f * static_cast<float>(c);  // separates strongly
      if (j == 7 && c == 2) v += 0.3f;
      d.h.row(i)[j] = v;
    }
  }
  return d;
}

}  // namespace

TEST(Words, FStatisticIsScikitLearnsFClassif) {
  if (run("/usr/bin/python3 -c 'import numpy, sklearn' 2>&1").exit_code != 0)
    GTEST_SKIP() << "no python3 with numpy and scikit-learn";
  const Data d = randomData();
  const semloc::WordStats s = semloc::wordStats(d.h, d.labels, 5);
  EXPECT_EQ(s.frames, 70u - 7u);
  EXPECT_EQ(s.class_frames[3], 0u);
  TempDir dir("fclassif");
  std::string text;
  for (std::size_t i = 0; i < d.h.rows; ++i) {
    if (d.labels[i] < 0) continue;  // as the figure: unlabeled frames take no part
    text += std::to_string(d.labels[i]);
    char b[32];
    for (std::size_t j = 0; j < d.h.cols; ++j) {
      std::snprintf(b, sizeof b, " %.9g", d.h.row(i)[j]);
      text += b;
    }
    text += "\n";
  }
  writeText(dir / "x.txt", text);
  const auto r = run("/usr/bin/python3 " + sourceDir() + "/tests/core/report/f_classif_reference.py " + (dir / "x.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream in(r.output);
  std::string line;
  std::size_t j = 0;
  for (; std::getline(in, line); ++j) {
    ASSERT_LT(j, s.dims) << r.output;
    if (line == "nan") {
      EXPECT_TRUE(std::isnan(s.f[j])) << "dimension " << j << ": " << s.f[j];
    } else {
      const double want = std::stod(line);
      EXPECT_NEAR(s.f[j], want, 1e-6 * std::max(1.0, std::abs(want))) << "dimension " << j;
    }
  }
  EXPECT_EQ(j, s.dims);
  EXPECT_TRUE(std::isnan(s.f[0])) << "an all-zero word";
  EXPECT_TRUE(std::isnan(s.f[5])) << "a constant word";
  // ranked by F: dimension 3 first, then 7; the undefined ones last
  EXPECT_EQ(s.ranking[0], 3u);
  EXPECT_EQ(s.ranking[1], 7u);
  EXPECT_EQ(std::set<std::size_t>(s.ranking.end() - 2, s.ranking.end()), (std::set<std::size_t>{0, 5}));
  EXPECT_EQ(s.topClass(3), 4u);
  EXPECT_EQ(s.topClass(7), 2u);
}

TEST(Words, InfiniteWhenNoSpreadWithinTheClasses) {
  semloc::Matrix h;
  h.rows = 4, h.cols = 1, h.data = {1, 1, 2, 2};
  const auto s = semloc::wordStats(h, {0, 0, 1, 1}, 2);
  EXPECT_TRUE(std::isinf(s.f[0]));
  const auto one = semloc::wordStats(h, {0, 0, 0, 0}, 2);
  EXPECT_TRUE(std::isnan(one.f[0])) << "one class: F undefined";
}

TEST(Words, HeatMapScalesEachWordOverTheClasses) {
  // 3 classes (2 frames each) + class 3 without frames; dims: positive, signed, all zero, uniform
  semloc::Matrix h;
  h.rows = 6, h.cols = 4;
  h.data = {0.3f, -1.5f, 0, 0.1f,  0.1f, -0.5f, 0, 0.1f,   // class 0: means 0.2, -1, 0, 0.1
            0.1f, 0.0f, 0, 0.1f,   0.1f, 0.0f, 0, 0.1f,    // class 1: means 0.1, 0
            0.0f, 1.0f, 0, 0.1f,   0.0f, 1.0f, 0, 0.1f};   // class 2: means 0, 1
  const auto s = semloc::wordStats(h, {0, 0, 1, 1, 2, 2}, 4);
  EXPECT_NEAR(s.mean[0 * 4 + 0], 0.2, 1e-7);
  EXPECT_NEAR(s.scaled(0, 0), 1.0, 1e-6);
  EXPECT_NEAR(s.scaled(1, 0), 0.5, 1e-6);
  EXPECT_NEAR(s.scaled(2, 0), 0.0, 1e-6);
  EXPECT_NEAR(s.scaled(0, 1), 0.0, 1e-6) << "signed: (mean - min) / (max - min)";
  EXPECT_NEAR(s.scaled(1, 1), 0.5, 1e-6);
  EXPECT_NEAR(s.scaled(2, 1), 1.0, 1e-6);
  EXPECT_TRUE(std::isnan(s.scaled(0, 2))) << "a word no class uses";
  EXPECT_NEAR(s.scaled(1, 3), 1.0, 1e-6) << "a word every class uses alike";
  EXPECT_TRUE(std::isnan(s.scaled(3, 0))) << "a class without frames";
  EXPECT_TRUE(s.signedValues());

  semloc::ClassList cl;
  cl.code = {"A", "B", "C", "D"};
  cl.name = {"Alpha", "Beta", "Gamma", "Delta"};
  const std::string svg = semloc::wordsSvg(s, cl, "t <&>");
  EXPECT_EQ(xmlProblem(svg), "");
  EXPECT_NE(svg.find("(mean - min) / (max - min)"), std::string::npos) << "the scaling is stated";
  // cells column by column in the drawn order, each column's classes in order
  const auto cols = semloc::wordsDrawn(s);
  ASSERT_EQ(cols.size(), 4u);
  const auto cells = rects(group(svg, "heatmap"));
  ASSERT_EQ(cells.size(), 16u);
  for (std::size_t j = 0; j < 4; ++j)
    for (std::size_t c = 0; c < 4; ++c) {
      const double v = s.scaled(c, cols[j]);
      EXPECT_EQ(cells[j * 4 + c].fill, std::isnan(v) ? "#e6e6e6" : semloc::heatColour(v)) << j << " " << c;
    }
  // grouped by the class of the highest mean: word 0 (A) before 1 (C); the unused word 2 last
  EXPECT_LT(std::find(cols.begin(), cols.end(), 0u) - cols.begin(), std::find(cols.begin(), cols.end(), 1u) - cols.begin());
  EXPECT_EQ(cols.back(), 2u);
}

TEST(Words, ManyDimensionsDrawTheMostSeparatingOnes) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.0f, 1.0f);
  semloc::Matrix h;
  h.rows = 60, h.cols = 300;
  std::vector<std::int32_t> labels;
  for (std::size_t i = 0; i < 60; ++i) {
    labels.push_back(static_cast<std::int32_t>(i % 3));
    for (std::size_t j = 0; j < 300; ++j) h.data.push_back(g(rng) + (j % 5 == 0 ? 0.5f * labels.back() : 0.0f));
  }
  auto s = semloc::wordStats(h, labels, 3);
  s.words = false;
  const auto cols = semloc::wordsDrawn(s);
  ASSERT_EQ(cols.size(), semloc::kWordsDrawn);
  EXPECT_EQ(std::set<std::size_t>(cols.begin(), cols.end()),
            std::set<std::size_t>(s.ranking.begin(), s.ranking.begin() + semloc::kWordsDrawn));
  semloc::ClassList cl;
  cl.code = {"A", "B", "C"};
  const std::string svg = semloc::wordsSvg(s, cl, "vlad");
  EXPECT_NE(svg.find("the 64 most separating of 300 dimensions"), std::string::npos);
  EXPECT_EQ(rects(group(svg, "heatmap")).size(), 64u * 3u);
}

// ------------------------------------------------------------------ the report

namespace {

semloc::PredictionArtifact predictions() {
  semloc::PredictionArtifact p;
  p.prov.stage = "classify";
  p.prov.version = "0.1.0";
  p.sequence = "test";
  p.classes.code = {"CR", "HA", "TR"};
  p.classes.name = {"Corridor", "Hall", "Technical Room"};
  const auto t = walk();
  p.frames = t.frames;
  p.classifier = "svm";
  p.predictions.label = t.predicted;
  p.predictions.score_kind = "votes";
  p.predictions.scores.rows = 10;
  p.predictions.scores.cols = 3;
  p.predictions.scores.data.assign(30, 0.0f);
  return p;
}

const Json kRecord = {{"path", "dir/pred.h5"}, {"xxh3_64", "0123456789abcdef"}};

}  // namespace

TEST(ReportFigures, KeysAndMarkdownOfTheTimelineAndTheWords) {
  semloc::Report r = semloc::buildReport(predictions(), "dir/pred.h5", kRecord, "T", nullptr);
  Json j = semloc::reportJson(r);
  EXPECT_EQ(j.at("figures"), Json({"confusion.svg", "timeline.svg"}));
  EXPECT_TRUE(j.at("separating_words").is_null());
  EXPECT_EQ(j.at("timeline").at("errors"), 4);
  EXPECT_EQ(j.at("timeline").at("room_changes"), 3);
  EXPECT_EQ(j.at("timeline").at("axis"), "frame");
  EXPECT_TRUE(j.at("timeline").at("raw_predictions").is_null());
  std::string md = semloc::reportMarkdown(r);
  EXPECT_NE(md.find("![timeline](timeline.svg)"), std::string::npos);
  EXPECT_EQ(md.find("words.svg"), std::string::npos);

  // words from a training histograms file
  TempDir d("report-figures");
  semloc::HistogramSet h;
  h.prov.stage = "encode";
  h.sequence = "train";
  h.classes = r.classes;
  h.encoding = "bow";
  h.detector = "us";
  h.feature = "fpfh";
  h.frames.id = {"a", "b", "c", "d", "e", "f"};
  h.frames.cloud = h.frames.id;
  h.frames.label = {0, 0, 1, 1, 2, 2};
  h.histograms.rows = 6, h.histograms.cols = 3;
  h.histograms.data = {0.9f, 0.1f, 0, 0.8f, 0.2f, 0, 0.1f, 0.5f, 0.4f, 0.2f, 0.5f, 0.3f, 0.3f, 0.3f, 0.4f, 0.4f, 0.3f, 0.3f};
  h.descriptors.assign(6, 10);
  semloc::writeHistograms(d / "h.h5", h);
  semloc::addTrainHistograms(r, d / "h.h5", {{"path", d / "h.h5"}, {"xxh3_64", "x"}});
  j = semloc::reportJson(r);
  EXPECT_EQ(j.at("figures"), Json({"confusion.svg", "timeline.svg", "words.svg"}));
  const Json& w = j.at("separating_words");
  EXPECT_EQ(w.at("unit"), "word");
  EXPECT_EQ(w.at("dims"), 3);
  EXPECT_EQ(w.at("frames"), 6);
  ASSERT_EQ(w.at("top").size(), 3u);
  const auto& s = *r.words;
  EXPECT_EQ(w.at("top")[0].at("index"), s.ranking[0]);
  EXPECT_NEAR(w.at("top")[0].at("f").get<double>(), s.f[s.ranking[0]], 1e-12);
  EXPECT_EQ(w.at("top")[0].at("class"), "CR") << "word 0 fires in CR";
  EXPECT_EQ(s.ranking[0], 0u);
  md = semloc::reportMarkdown(r);
  EXPECT_NE(md.find("![words per room](words.svg)"), std::string::npos);
  char row[64];
  std::snprintf(row, sizeof row, "| 1 | 0 | %.2f | CR Corridor |", s.f[0]);
  EXPECT_NE(md.find(row), std::string::npos) << md;

  // written beside report.json; a later report without the histograms removes it
  semloc::writeReport(d / "r", r);
  EXPECT_TRUE(fs::exists(d.path() / "r/words.svg"));
  EXPECT_EQ(readText(d / "r/timeline.svg"), semloc::timelineSvg(r));
  semloc::writeReport(d / "r", semloc::buildReport(predictions(), "dir/pred.h5", kRecord, "T", nullptr));
  EXPECT_FALSE(fs::exists(d.path() / "r/words.svg"));
  EXPECT_TRUE(fs::exists(d.path() / "r/timeline.svg"));

  // histograms of other classes are refused, naming the file
  h.classes.code = {"CR", "TR", "HA"};
  semloc::writeHistograms(d / "other.h5", h);
  const std::string e = errorOf([&] { semloc::addTrainHistograms(r, d / "other.h5", nullptr); });
  EXPECT_NE(e.find(d / "other.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("not those of the scored predictions"), std::string::npos) << e;
}

TEST(ReportFigures, RawPredictionsMustBeTheSameFramesAndClasses) {
  semloc::Report r = semloc::buildReport(predictions(), "dir/pred.h5", kRecord, "T", nullptr);
  const Json raw_rec = {{"path", "raw.h5"}, {"xxh3_64", "1"}};
  auto raw = predictions();
  raw.predictions.label = {0, 0, 0, 1, 1, 1, 1, 1, 1, 1};
  semloc::addRawPredictions(r, raw, "raw.h5", raw_rec);
  const Json j = semloc::reportJson(r);
  EXPECT_EQ(j.at("timeline").at("raw_predictions"), raw_rec);
  EXPECT_EQ(j.at("timeline").at("raw_errors"), 5);
  EXPECT_EQ(j.at("timeline").at("errors"), 4);
  EXPECT_NE(semloc::timelineSvg(r).find("id=\"smoothed\""), std::string::npos);

  auto fewer = predictions();
  fewer.frames = fewer.frames.slice(0, 9);
  fewer.predictions.label.resize(9);
  EXPECT_NE(errorOf([&] { semloc::addRawPredictions(r, fewer, "raw.h5", raw_rec); }).find("raw.h5: the unsmoothed predictions have 9 frames"),
            std::string::npos);
  auto other = predictions();
  other.frames.id[4] = "zz";
  EXPECT_NE(errorOf([&] { semloc::addRawPredictions(r, other, "raw.h5", raw_rec); }).find("frame 4 is 'zz'"),
            std::string::npos);
  other = predictions();
  other.classes.code = {"CR", "HA", "XX"};
  EXPECT_NE(errorOf([&] { semloc::addRawPredictions(r, other, "raw.h5", raw_rec); }).find("its classes"),
            std::string::npos);
  other = predictions();
  other.predictions.label[0] = 7;
  EXPECT_NE(errorOf([&] { semloc::addRawPredictions(r, other, "raw.h5", raw_rec); }).find("outside the 3 classes"),
            std::string::npos);
}
