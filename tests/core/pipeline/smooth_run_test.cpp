// core/pipeline smooth_run: the smooth stage's joins (frame order and restarts
// from the manifest's or the predictions' own timestamps, the model's class
// list and score kind) and its before/after metrics, on hand-made artifacts.
#include "semloc/smooth_run.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "semloc/error.hpp"
#include "test_support.hpp"

using namespace semloc;
using semloc::test::errorOf;

namespace {

ClassList classes() {
  ClassList c;
  c.code = {"CR", "HA"};
  c.name = {"Corridor", "Hall"};
  return c;
}

/// Six frames te0..te5; truth 0 0 0 1 1 -1 (the last unlabelled); raw labels
/// 0 1 0 1 0 1 with scores of kind "probability" leaning to them.
PredictionArtifact predictions() {
  PredictionArtifact p;
  p.sequence = "test";
  p.classes = classes();
  p.classifier = "knn";
  p.predictions.score_kind = "probability";
  p.predictions.scores.cols = 2;
  const std::vector<std::int32_t> truth = {0, 0, 0, 1, 1, -1}, raw = {0, 1, 0, 1, 0, 1};
  for (std::size_t i = 0; i < truth.size(); ++i) {
    p.frames.id.push_back("te" + std::to_string(i));
    p.frames.cloud.push_back("/nowhere/te" + std::to_string(i) + ".pcd");
    p.frames.label.push_back(truth[i]);
    p.predictions.label.push_back(raw[i]);
    p.predictions.scores.data.push_back(raw[i] == 0 ? 0.6f : 0.4f);
    p.predictions.scores.data.push_back(raw[i] == 0 ? 0.4f : 0.6f);
    ++p.predictions.scores.rows;
  }
  return p;
}

/// A model trained on a walk CR x4, HA x4 (no calibration: scores are the classifier's).
ModelInfo model() {
  ModelInfo m;
  m.classifier = "knn";
  m.classes = classes();
  m.sequence = "train";
  m.train_labels = {0, 0, 0, 0, 1, 1, 1, 1};
  for (std::size_t i = 0; i < m.train_labels.size(); ++i) m.train_ids.push_back("tr" + std::to_string(i));
  return m;
}

/// A manifest of the test sequence with the given timestamps (NaN: none) for te0..te5.
Manifest manifestWith(const std::vector<double>& ts, const std::string& path = "m.json") {
  std::string frames;
  for (std::size_t i = 0; i < ts.size(); ++i)
    frames += std::string(i ? "," : "") + R"({"id":"te)" + std::to_string(i) + R"(","cloud":"te)" +
              std::to_string(i) + R"(.pcd")" + (std::isnan(ts[i]) ? "" : ",\"timestamp\":" + std::to_string(ts[i])) +
              "}";
  return parseManifest(R"({"classes":[{"code":"CR"},{"code":"HA"}],"sequences":{"test":[)" + frames + "]}}", path);
}


const double kNone = std::numeric_limits<double>::quiet_NaN();

}  // namespace

TEST(FrameTiming, AsListedWithoutTimestamps) {
  const auto t = frameTiming(predictions(), "p.h5", nullptr, 0);
  EXPECT_EQ(t.order, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_TRUE(t.resets.empty());
  EXPECT_EQ(t.restarts, 0u);
  EXPECT_EQ(t.source, "");
  EXPECT_EQ(errorOf([] { frameTiming(predictions(), "p.h5", nullptr, 5); }),
            "--reset-gap needs timestamps: --manifest, or predictions whose frames carry them");
}

TEST(FrameTiming, ThePredictionsOwnTimestamps) {
  auto p = predictions();
  p.frames.timestamp = {5, 4, 3, 2, 1, 0};  // reversed in time
  auto t = frameTiming(p, "p.h5", nullptr, 0);
  EXPECT_EQ(t.order, (std::vector<std::size_t>{5, 4, 3, 2, 1, 0}));
  EXPECT_EQ(t.source, "p.h5");
  EXPECT_TRUE(t.resets.empty());
  p.frames.timestamp = {0, 1, 2, 30, 31, 32};
  t = frameTiming(p, "p.h5", nullptr, 10);  // a 28 s gap before frame 3
  EXPECT_EQ(t.resets, (std::vector<bool>{false, false, false, true, false, false}));
  EXPECT_EQ(t.restarts, 1u);
  p.frames.timestamp = {kNone, kNone, kNone, kNone, kNone, kNone};  // a column of NaN: none
  EXPECT_EQ(frameTiming(p, "p.h5", nullptr, 0).order, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_NE(errorOf([&] { frameTiming(p, "p.h5", nullptr, 1); }).find("p.h5: --reset-gap needs timestamps"),
            std::string::npos);
  p.frames.timestamp = {0, 1, kNone, 3, 4, 5};  // some only
  EXPECT_EQ(errorOf([&] { frameTiming(p, "p.h5", nullptr, 0); }).rfind("p.h5: sequence 'test': ", 0), 0u);
}

TEST(FrameTiming, TheManifestsTimestampsJoinedByFrameId) {
  const Manifest m = manifestWith({0, 1, 2, 60, 3, 4});
  auto p = predictions();
  p.frames.timestamp = {5, 4, 3, 2, 1, 0};  // the manifest's win
  const auto t = frameTiming(p, "p.h5", &m, 30);
  EXPECT_EQ(t.order, (std::vector<std::size_t>{0, 1, 2, 4, 5, 3}));
  EXPECT_EQ(t.resets, (std::vector<bool>{false, false, false, false, false, true}));
  EXPECT_EQ(t.source, "m.json");
  // without timestamps in the manifest: as listed, and --reset-gap has nothing to go by
  const Manifest plain = manifestWith({kNone, kNone, kNone, kNone, kNone, kNone});
  EXPECT_EQ(frameTiming(p, "p.h5", &plain, 0).order, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(errorOf([&] { frameTiming(p, "p.h5", &plain, 1); }),
            "m.json: --reset-gap needs timestamps, and sequence 'test' has none");
  // a frame of the predictions the manifest lacks
  const Manifest shorter = manifestWith({0, 1, 2, 3, 4});
  EXPECT_EQ(errorOf([&] { frameTiming(p, "p.h5", &shorter, 0); }),
            "m.json: sequence 'test' has no frame 'te5' (frame 5 of p.h5)");
  // another sequence name
  p.sequence = "elsewhere";
  EXPECT_NE(errorOf([&] { frameTiming(p, "p.h5", &m, 0); }).find("(the sequence of p.h5)"), std::string::npos);
}

TEST(SmoothPredictions, TheFilterInFrameOrderAndTheMetricsOfTheLabelledFrames) {
  SmoothGrid grid;
  grid.window = {3};
  auto p = predictions();
  p.frames.timestamp = {5, 4, 3, 2, 1, 0};
  const auto r = smoothPredictions(p, "p.h5", model(), "model.h5", "", "window", 0, grid);
  EXPECT_EQ(r.timing.order, (std::vector<std::size_t>{5, 4, 3, 2, 1, 0}));
  EXPECT_EQ(r.choice.method, "window");
  EXPECT_EQ(r.choice.options.window, 3);
  // the library's filter over the same order
  const auto expect =
      smoothSequence(p.predictions, r.timing.order, "window", r.choice.transition, r.choice.initial, r.choice.options);
  EXPECT_EQ(r.smoothed.predictions.label, expect.label);
  EXPECT_EQ(r.smoothed.predictions.scores.data, expect.scores.data);
  EXPECT_EQ(r.smoothed.predictions.score_kind, "window_votes");
  // the input's header and classifier, no provenance (the caller's)
  EXPECT_EQ(r.smoothed.frames.id, p.frames.id);
  EXPECT_EQ(r.smoothed.sequence, "test");
  EXPECT_EQ(r.smoothed.classifier, "knn");
  EXPECT_EQ(r.smoothed.prov.stage, "");
  // counted by hand: changed labels over all frames, accuracy over the five labelled ones
  std::size_t changed = 0, correct_before = 0, correct_after = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    changed += expect.label[i] != p.predictions.label[i];
    if (i < 5) {
      correct_before += p.frames.label[i] == p.predictions.label[i];
      correct_after += p.frames.label[i] == expect.label[i];
    }
  }
  EXPECT_EQ(r.changed, changed);
  ASSERT_TRUE(r.before && r.after);
  EXPECT_EQ(r.before->n_frames, 5u);
  EXPECT_EQ(r.before->correct, 3);
  EXPECT_EQ(r.before->accuracy, 3.0 / 5.0);
  EXPECT_EQ(r.after->correct, static_cast<std::int64_t>(correct_after));
  EXPECT_EQ(r.after->accuracy, static_cast<double>(correct_after) / 5.0);
  EXPECT_EQ(correct_before, 3u);

  // none: a copy, nothing changed
  const auto none = smoothPredictions(p, "p.h5", model(), "model.h5", "", "none", 0, grid);
  EXPECT_EQ(none.changed, 0u);
  EXPECT_EQ(none.smoothed.predictions.label, p.predictions.label);
  EXPECT_EQ(none.after->accuracy, none.before->accuracy);
  // nothing labelled: no metrics
  for (auto& l : p.frames.label) l = -1;
  const auto unlabelled = smoothPredictions(p, "p.h5", model(), "model.h5", "", "window", 0, grid);
  EXPECT_FALSE(unlabelled.before.has_value());
  EXPECT_FALSE(unlabelled.after.has_value());
}

TEST(SmoothPredictions, TheModelMustBeThePredictions) {
  SmoothGrid grid;
  grid.window = {3};
  auto other = model();
  other.classes.code = {"CR", "PO"};
  EXPECT_EQ(errorOf([&] { smoothPredictions(predictions(), "p.h5", other, "model.h5", "", "window", 0, grid); }),
            "p.h5: class list (CR, HA) differs from the model's (CR, PO) (model model.h5)");
  // a model with one training frame has no room change to learn
  auto tiny = model();
  tiny.train_labels = {0};
  tiny.train_ids = {"tr0"};
  EXPECT_EQ(errorOf([&] { smoothPredictions(predictions(), "p.h5", tiny, "model.h5", "", "window", 0, grid); })
                .rfind("model.h5: ", 0),
            0u);
  // a manifest file that is not there names itself
  EXPECT_NE(errorOf([&] {
              smoothPredictions(predictions(), "p.h5", model(), "model.h5", "/nowhere/m.json", "window", 0, grid);
            }).find("/nowhere/m.json"),
            std::string::npos);
}
