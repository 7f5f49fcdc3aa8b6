// The `smooth` executable: a tiny knn model trained on a sequence of rooms,
// predictions written with the library, the real stage run on them and its
// output compared with the library's smoothSequence; causality across a
// truncated artifact; frame order and resets from a manifest; bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "semloc/model.hpp"
#include "semloc/schema.hpp"
#include "semloc/smooth.hpp"
#include "test_support.hpp"

using namespace semloc::test;

namespace {

const std::vector<std::string> kCodes = {"CR", "HA", "PO"};

semloc::ClassList classes() {
  semloc::ClassList c;
  c.code = kCodes;
  c.name = {"Corridor", "Hall", "Professor Office"};
  return c;
}

/// Training sequence in walking order: runs of rooms; class c has its mass in bins 2c, 2c+1.
semloc::HistogramSet trainingHistograms() {
  semloc::HistogramSet h;
  h.prov.stage = "test";
  h.sequence = "train";
  h.classes = classes();
  h.encoding = "bow";
  h.detector = "uniform";
  h.feature = "shot";
  h.histograms.cols = 6;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const std::vector<std::pair<int, int>> runs = {{0, 8}, {1, 6}, {2, 7}, {0, 4}, {1, 5}};
  for (auto [c, n] : runs)
    for (int i = 0; i < n; ++i) {
      const std::size_t f = h.frames.size();
      h.frames.id.push_back("tr" + std::to_string(f));
      h.frames.cloud.push_back("/nowhere/tr" + std::to_string(f) + ".pcd");
      h.frames.label.push_back(c);
      h.descriptors.push_back(10);
      std::vector<float> row(6);
      float sum = 0;
      for (int d = 0; d < 6; ++d) sum += row[d] = (d / 2 == c ? 2.0f : 0.0f) + u(rng);
      for (float v : row) h.histograms.data.push_back(v / sum);
      ++h.histograms.rows;
    }
  return h;
}

/// Test-sequence predictions: truth in runs, noisy scores of `kind` biased
/// towards the truth (so some raw labels are wrong), raw label = argmax.
semloc::PredictionArtifact testPredictions(std::size_t n, std::uint32_t seed, const std::string& kind = "calibrated") {
  semloc::PredictionArtifact p;
  p.prov.stage = "classify";
  p.sequence = "test";
  p.classes = classes();
  p.classifier = "knn";
  p.predictions.score_kind = kind;
  p.predictions.scores.cols = 3;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const int truth = static_cast<int>((i / 7) % 3);
    p.frames.id.push_back("te" + std::to_string(i));
    p.frames.cloud.push_back("/nowhere/te" + std::to_string(i) + ".pcd");
    p.frames.label.push_back(truth);
    std::vector<double> s(3);
    double sum = 0;
    for (int c = 0; c < 3; ++c) sum += s[c] = u(rng) + (c == truth ? 0.6 : 0.0);
    std::size_t best = 0;
    for (int c = 0; c < 3; ++c) {
      const float v = kind == "votes" ? static_cast<float>(std::floor(3 * s[c] / sum + 0.5))
                                      : static_cast<float>(s[c] / sum);
      p.predictions.scores.data.push_back(v);
    }
    const float* row = p.predictions.scores.data.data() + i * 3;
    for (std::size_t c = 1; c < 3; ++c)
      if (row[c] > row[best]) best = c;
    p.predictions.label.push_back(static_cast<std::int32_t>(best));
    ++p.predictions.scores.rows;
  }
  return p;
}

semloc::PredictionArtifact truncated(const semloc::PredictionArtifact& p, std::size_t rows) {
  semloc::PredictionArtifact t = p;
  t.frames.id.resize(rows);
  t.frames.cloud.resize(rows);
  t.frames.label.resize(rows);
  t.predictions.label.resize(rows);
  t.predictions.scores.rows = rows;
  t.predictions.scores.data.resize(rows * 3);
  return t;
}

std::vector<std::size_t> identity(std::size_t n) {
  std::vector<std::size_t> o(n);
  for (std::size_t i = 0; i < n; ++i) o[i] = i;
  return o;
}

void expectFailsNaming(const std::string& cmd, const std::string& file, const std::string& out,
                       const std::string& what = "") {
  auto r = run(cmd);
  EXPECT_NE(r.exit_code, 0) << cmd << "\n" << r.output;
  EXPECT_NE(r.output.find(file), std::string::npos) << "error must name " << file << ":\n" << r.output;
  if (!what.empty()) {
    EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(out)) << out << " left behind";
  for (const auto& e : fs::directory_iterator(fs::path(out).parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "temporary " << e.path() << " left behind";
}

class SmoothStage : public ::testing::Test {
 protected:
  void SetUp() override {
    const semloc::HistogramSet h = trainingHistograms();
    semloc::Provenance prov;
    prov.stage = "train";
    model_ = semloc::trainModel(h, d / "train.h5", "knn", semloc::resolveClassifierParams("knn", {"k=3"}, std::nullopt),
                                prov);
    semloc::writeModel(d / "model.h5", model_.info, *model_.classifier);
    ASSERT_TRUE(model_.info.calibration && model_.info.calibration->folds == 5) << "trainModel calibrates";
    // as a model of an older semloc, or trained with --calibration-folds 0: no out-of-fold scores
    auto plain = semloc::trainModel(h, d / "train.h5", "knn",
                                    semloc::resolveClassifierParams("knn", {"k=3"}, std::nullopt), prov, 0);
    ASSERT_FALSE(plain.info.calibration);
    semloc::writeModel(d / "plain-model.h5", plain.info, *plain.classifier);
    pred_ = testPredictions(40, 3);
    semloc::writePredictions(d / "pred.h5", pred_);
  }
  std::string smooth(const std::string& pred, const std::string& args, const std::string& out) const {
    return bin("smooth") + " --predictions " + pred + " --model " + (d / "model.h5") + " " + args + " --out " + out;
  }
  /// The library on the same input (the model as read back): the same
  /// choice among the same grid, then the same filter.
  semloc::PredictionSet library(const semloc::PredictionSet& p, const std::string& method,
                                const semloc::SmoothGrid& grid, const std::vector<std::size_t>& order,
                                const std::vector<bool>& resets = {}, const std::string& model = "model.h5") const {
    const auto info = semloc::readModel(d / model).info;
    const auto c = semloc::chooseSmoothing(method, info, grid);
    return semloc::smoothSequence(p, order, c.filterMethod(), c.transition, c.initial, c.options, resets);
  }
  TempDir d{"smooth"};
  semloc::Model model_;
  semloc::PredictionArtifact pred_;
};

}  // namespace

TEST_F(SmoothStage, HmmMatchesTheLibraryAndScoreReadsIt) {
  const std::string out = d / "s.h5";
  // one candidate: applied as given (a choice among several would pass the raw labels through here: the
  // fixture's 3-nn is right on every out-of-fold training frame, see VotesWindowAndNone)
  auto r = run(smooth(d / "pred.h5", "--method hmm --emission likelihood --transition symmetric --prior 0.5 --floor 0.02", out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = semloc::readPredictions(out);
  EXPECT_EQ(s.predictions.score_kind, "hmm_filtered");
  EXPECT_EQ(s.frames.id, pred_.frames.id);
  EXPECT_EQ(s.frames.label, pred_.frames.label);
  EXPECT_EQ(s.classes.code, pred_.classes.code);
  EXPECT_EQ(s.sequence, "test");
  EXPECT_EQ(s.classifier, "knn");
  semloc::SmoothGrid grid;
  grid.emission = {"likelihood"};
  grid.transition = {"symmetric"};
  grid.prior = {0.5};
  grid.floor = {0.02};
  const auto lib = library(pred_.predictions, "hmm", grid, identity(40));
  EXPECT_EQ(s.predictions.label, lib.label);
  EXPECT_EQ(s.predictions.scores.data, lib.scores.data);
  EXPECT_NE(s.predictions.label, pred_.predictions.label) << "the test data must give the filter something to do";
  // provenance
  EXPECT_EQ(s.prov.stage, "smooth");
  EXPECT_EQ(s.prov.params.at("method"), "hmm");
  EXPECT_EQ(s.prov.params.at("prior"), 0.5);
  EXPECT_EQ(s.prov.params.at("floor"), 0.02);
  const auto info = semloc::readModel(d / "model.h5").info;
  const auto chosen = semloc::chooseSmoothing("hmm", info, grid);
  EXPECT_FALSE(chosen.tuned);
  EXPECT_FALSE(chosen.passthrough);
  EXPECT_EQ(s.prov.params.at("passthrough"), false);
  EXPECT_EQ(s.prov.params.at("tuned"), false);
  EXPECT_EQ(s.prov.params.at("transition_model"), chosen.options.transition);
  EXPECT_EQ(s.prov.params.at("emission"), chosen.options.emission);
  EXPECT_EQ(s.prov.params.at("temperature"), info.calibration->fit.temperature);
  EXPECT_EQ(s.prov.params.at("cv"), chosen.cv);
  EXPECT_EQ(s.prov.params.at("cv").at("grid").size(), 1u) << "still evaluated out of fold";
  const auto a = semloc::transitionMatrix(info.train_labels, 3, 0.5, chosen.options.transition);
  ASSERT_EQ(s.prov.params.at("transition").size(), 3u);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j) EXPECT_EQ(s.prov.params.at("transition")[i][j].get<double>(), a[i * 3 + j]);
  EXPECT_EQ(s.prov.params.at("initial").size(), 3u);
  ASSERT_EQ(s.prov.inputs.size(), 2u);
  EXPECT_EQ(s.prov.inputs.at(0).at("path"), d / "pred.h5");
  EXPECT_EQ(s.prov.inputs.at(1).at("path"), d / "model.h5");
  // report lines
  EXPECT_NE(r.output.find("smooth: method hmm"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("evaluated by 5-block cross-validation on the 30 training frames"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("changed the label of "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" -> "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("smooth: wrote " + out), std::string::npos) << r.output;
  // score takes the smoothed artifact as it takes classify's
  r = run(bin("score") + " --predictions " + out + " --out-dir " + (d / "report"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d / "report/report.json"));
}

TEST_F(SmoothStage, VotesWindowAndNone) {
  const auto votes = testPredictions(30, 11, "votes");
  semloc::writePredictions(d / "votes.h5", votes);
  // votes of a model without out-of-fold scores: one candidate of every entry, nothing to choose
  auto plain = [&](const std::string& args) {
    return bin("smooth") + " --predictions " + (d / "votes.h5") + " --model " + (d / "plain-model.h5") + " " + args +
           " --out " + (d / "vh.h5");
  };
  auto r = run(plain("--method hmm"));
  EXPECT_NE(r.exit_code, 0) << "several candidates and no out-of-fold scores to choose by";
  EXPECT_NE(r.output.find("no out-of-fold predictions"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "vh.h5"));
  r = run(plain("--method hmm --emission posterior --transition directed --prior 1 --floor 0.01"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  semloc::SmoothGrid fixed;
  fixed.emission = {"posterior"};
  fixed.transition = {"directed"};
  fixed.prior = {1};
  fixed.floor = {0.01};
  const auto vh = semloc::readPredictions(d / "vh.h5");
  EXPECT_EQ(vh.predictions.label, library(votes.predictions, "hmm", fixed, identity(30), {}, "plain-model.h5").label);
  EXPECT_TRUE(vh.prov.params.at("cv").is_null()) << "nothing evaluated without out-of-fold scores";
  EXPECT_EQ(vh.prov.params.at("tuned"), false);

  // the default grid on a model whose out-of-fold labels are all right: no filter beats them, they pass through
  r = run(smooth(d / "pred.h5", "--method hmm", d / "pass.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto pass = semloc::readPredictions(d / "pass.h5");
  EXPECT_EQ(pass.prov.params.at("passthrough"), true);
  EXPECT_EQ(pass.predictions.label, pred_.predictions.label);
  EXPECT_EQ(pass.predictions.scores.data, pred_.predictions.scores.data);
  EXPECT_NE(r.output.find("passed through"), std::string::npos) << r.output;

  r = run(smooth(d / "pred.h5", "--method window --window 3", d / "w.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto w = semloc::readPredictions(d / "w.h5");
  EXPECT_EQ(w.predictions.score_kind, "window_votes");
  semloc::SmoothGrid three;
  three.window = {3};
  const auto lib = library(pred_.predictions, "window", three, identity(40));
  EXPECT_EQ(w.predictions.label, lib.label);
  EXPECT_EQ(w.predictions.scores.data, lib.scores.data);
  EXPECT_EQ(w.prov.params.at("window"), 3);
  EXPECT_FALSE(w.prov.params.contains("prior")) << "the window vote records only what it used";
  EXPECT_TRUE(w.prov.params.at("cv").at("chosen").contains("window"));

  r = run(smooth(d / "pred.h5", "--method none", d / "n.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto n = semloc::readPredictions(d / "n.h5");
  EXPECT_EQ(n.predictions.label, pred_.predictions.label);
  EXPECT_EQ(n.predictions.scores.data, pred_.predictions.scores.data);
  EXPECT_EQ(n.predictions.score_kind, "calibrated");
  EXPECT_NE(r.output.find("changed the label of 0 of 40 frames"), std::string::npos) << r.output;
}

// Frame t of the output depends on frames <= t only: the smoothed truncated
// artifact is the first rows of the smoothed full one, byte for byte.
TEST_F(SmoothStage, CausalAcrossATruncatedArtifact) {
  for (const std::string method : {"hmm", "window"})
    for (std::size_t t : {std::size_t{1}, std::size_t{13}, std::size_t{29}}) {
      const std::string cut = d / ("cut" + std::to_string(t) + ".h5");
      semloc::writePredictions(cut, truncated(pred_, t));
      auto r = run(smooth(d / "pred.h5", "--method " + method, d / "full-out.h5"));
      ASSERT_EQ(r.exit_code, 0) << r.output;
      r = run(smooth(cut, "--method " + method, d / "cut-out.h5"));
      ASSERT_EQ(r.exit_code, 0) << r.output;
      const auto f = semloc::readPredictions(d / "full-out.h5"), c = semloc::readPredictions(d / "cut-out.h5");
      ASSERT_EQ(c.predictions.label.size(), t);
      for (std::size_t i = 0; i < t; ++i) EXPECT_EQ(f.predictions.label[i], c.predictions.label[i]) << method << i;
      EXPECT_EQ(std::memcmp(f.predictions.scores.data.data(), c.predictions.scores.data.data(), t * 3 * sizeof(float)),
                0)
          << method << " truncated at " << t;
      fs::remove(d / "full-out.h5");
      fs::remove(d / "cut-out.h5");
    }
}

// With --manifest the frames are taken in timestamp order, and --reset-gap
// restarts the filter at a time gap.
TEST_F(SmoothStage, ManifestTimestampsOrderAndReset) {
  // timestamps: the artifact's frames reversed in time, with a 60 s gap between frames 20 and 19
  std::vector<std::optional<double>> ts(40);
  std::string frames;
  for (std::size_t i = 0; i < 40; ++i) {
    ts[i] = (39.0 - static_cast<double>(i)) * 0.5 + (i < 20 ? 60.0 : 0.0);
    frames += std::string(i ? "," : "") + R"({"id":"te)" + std::to_string(i) + R"(","cloud":"te)" + std::to_string(i) +
              R"(.pcd","timestamp":)" + std::to_string(*ts[i]) + "}";
  }
  writeText(d / "m.json", R"({"classes":[{"code":"CR"},{"code":"HA"},{"code":"PO"}],"sequences":{"test":[)" +
                              frames + "]}}");
  const auto order = semloc::frameOrder(ts);
  ASSERT_EQ(order.front(), 39u);
  const auto resets = semloc::resetsAtGaps(ts, order, 10.0);
  ASSERT_TRUE(resets[20]);
  for (const std::string method : {"hmm", "window"}) {
    // one candidate each: the grid's choice here passes the raw labels through (window 1), which no order changes
    const std::string w = method == "window" ? " --window 3" : " --emission posterior --transition stay --prior 1 --floor 0.01";
    semloc::SmoothGrid grid;
    if (method == "window") grid.window = {3};
    if (method == "hmm") {
      grid.emission = {"posterior"};
      grid.transition = {"stay"};
      grid.prior = {1};
      grid.floor = {0.01};
    }
    auto r = run(smooth(d / "pred.h5", "--method " + method + w + " --manifest " + (d / "m.json") + " --reset-gap 10",
                        d / "o.h5"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto s = semloc::readPredictions(d / "o.h5");
    const auto want = library(pred_.predictions, method, grid, order, resets);
    EXPECT_EQ(s.predictions.label, want.label) << method;
    EXPECT_EQ(s.predictions.scores.data, want.scores.data) << method;
    EXPECT_EQ(s.frames.id, pred_.frames.id) << "rows stay in artifact order";
    ASSERT_EQ(s.prov.inputs.size(), 3u);
    EXPECT_EQ(s.prov.inputs.at(2).at("path"), d / "m.json");
    EXPECT_EQ(s.prov.params.at("reset_gap"), 10.0);
    // the test can tell: artifact order, or no reset, gives other scores
    EXPECT_NE(want.scores.data, library(pred_.predictions, method, grid, identity(40)).scores.data) << method;
    EXPECT_NE(want.scores.data, library(pred_.predictions, method, grid, order).scores.data) << method;
    fs::remove(d / "o.h5");
  }
  // a manifest without timestamps: manifest (= artifact) order
  std::string plain;
  for (std::size_t i = 0; i < 40; ++i)
    plain += std::string(i ? "," : "") + R"({"id":"te)" + std::to_string(i) + R"(","cloud":"te)" + std::to_string(i) +
             R"(.pcd"})";
  writeText(d / "plain.json", R"({"classes":[{"code":"CR"},{"code":"HA"},{"code":"PO"}],"sequences":{"test":[)" +
                                  plain + "]}}");
  auto r = run(smooth(d / "pred.h5", "--method hmm --manifest " + (d / "plain.json"), d / "p.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(semloc::readPredictions(d / "p.h5").predictions.scores.data,
            library(pred_.predictions, "hmm", {}, identity(40)).scores.data);
  // ...where --reset-gap has nothing to work with
  expectFailsNaming(smooth(d / "pred.h5", "--method hmm --reset-gap 5 --manifest " + (d / "plain.json"), d / "x.h5"),
                    d / "plain.json", d / "x.h5", "timestamps");
  // some frames with a timestamp, others without
  writeText(d / "mixed.json", [&] {
    std::string m;
    for (std::size_t i = 0; i < 40; ++i)
      m += std::string(i ? "," : "") + R"({"id":"te)" + std::to_string(i) + R"(","cloud":"te)" + std::to_string(i) +
           ".pcd\"" + (i == 7 ? std::string() : ",\"timestamp\":" + std::to_string(i)) + "}";
    return R"({"classes":[{"code":"CR"},{"code":"HA"},{"code":"PO"}],"sequences":{"test":[)" + m + "]}}";
  }());
  expectFailsNaming(smooth(d / "pred.h5", "--method hmm --manifest " + (d / "mixed.json"), d / "x.h5"),
                    d / "mixed.json", d / "x.h5", "timestamp");
  // a frame the manifest does not list
  writeText(d / "short.json",
            R"({"classes":[{"code":"CR"}],"sequences":{"test":[{"id":"te0","cloud":"a.pcd","timestamp":1}]}})");
  expectFailsNaming(smooth(d / "pred.h5", "--method hmm --manifest " + (d / "short.json"), d / "x.h5"),
                    d / "short.json", d / "x.h5", "te1");
  // no such sequence
  writeText(d / "other.json",
            R"({"classes":[{"code":"CR"}],"sequences":{"elsewhere":[{"id":"te0","cloud":"a.pcd"}]}})");
  expectFailsNaming(smooth(d / "pred.h5", "--method hmm --manifest " + (d / "other.json"), d / "x.h5"),
                    d / "other.json", d / "x.h5", "no sequence 'test'");
}

TEST_F(SmoothStage, BadInputsFailNamingTheFile) {
  const std::string out = d / "x.h5";
  // the predictions' class list is not the model's
  auto other = pred_;
  other.classes.code[2] = "XX";
  semloc::writePredictions(d / "otherclasses.h5", other);
  expectFailsNaming(smooth(d / "otherclasses.h5", "--method hmm", out), d / "otherclasses.h5", out, "class list");
  // missing files, wrong kinds
  expectFailsNaming(smooth(d / "nope.h5", "--method hmm", out), d / "nope.h5", out, "no such");
  expectFailsNaming(bin("smooth") + " --predictions " + (d / "pred.h5") + " --model " + (d / "nomodel.h5") +
                        " --method hmm --out " + out,
                    d / "nomodel.h5", out, "no such");
  expectFailsNaming(smooth(d / "model.h5", "--method hmm", out), d / "model.h5", out, "'model' artifact");
  expectFailsNaming(smooth(d / "pred.h5", "--method hmm --manifest " + (d / "none.json"), out), d / "none.json", out);
  // a model with one training frame has no transition to learn from
  auto info = model_.info;
  info.train_labels.resize(1);
  info.train_ids.resize(1);
  info.calibration.reset();
  semloc::writeModel(d / "one.h5", info, *model_.classifier);
  expectFailsNaming(bin("smooth") + " --predictions " + (d / "pred.h5") + " --model " + (d / "one.h5") +
                        " --method hmm --out " + out,
                    d / "one.h5", out, "training frame");
  // an emission floor that would flatten 3 classes
  expectFailsNaming(smooth(d / "pred.h5", "--method hmm --floor 0.4", out), "--floor", out);
  // --reset-gap without timestamps to measure gaps
  expectFailsNaming(smooth(d / "pred.h5", "--method hmm --reset-gap 3", out), "--reset-gap", out);
  // an already smoothed artifact has no classifier scores for the hmm
  ASSERT_EQ(run(smooth(d / "pred.h5", "--method window", d / "w.h5")).exit_code, 0);
  expectFailsNaming(smooth(d / "w.h5", "--method hmm", out), d / "w.h5", out, "window_votes");
  // scores another model made: the model calibrates, these are not calibrated
  const auto votes = testPredictions(30, 11, "votes");
  semloc::writePredictions(d / "votes.h5", votes);
  expectFailsNaming(smooth(d / "votes.h5", "--method hmm", out), d / "votes.h5", out, "calibrates");
  // usage errors: exit 2, nothing written
  for (const std::string bad : {"--method viterbi", "--method window --window 0", "--method window --window 2.5",
                                "--method hmm --prior -1", "--method hmm --floor nan", "--method hmm --floor 1",
                                "--method hmm --reset-gap -2", "--method hmm --prior inf", "--method hmm --prior 1,,2",
                                "--method hmm --transition sideways", "--method hmm --emission odds",
                                "--method window --window 3,07", "--method hmm --floor 0x1", ""}) {
    auto r = run(smooth(d / "pred.h5", bad, out));
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
}
