// smooth: temporal smoothing of a predictions artifact -> predictions artifact (same schema, for score)
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>

#include "semloc/error.hpp"
#include "semloc/hash.hpp"
#include "semloc/manifest.hpp"
#include "semloc/model.hpp"
#include "semloc/schema.hpp"
#include "semloc/smooth.hpp"
#include "semloc/stage_options.hpp"

namespace {

std::string classCodes(const semloc::ClassList& c) {
  std::string s;
  for (const auto& code : c.code) s += (s.empty() ? "" : ", ") + code;
  return "(" + s + ")";
}

std::string fraction(std::size_t num, std::size_t den) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", den ? static_cast<double>(num) / static_cast<double>(den) : 0.0);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  semloc::StageCli cli("smooth",
                       "Temporal smoothing of a predictions artifact with the room changes of the model's training "
                       "sequence (causal: frame t uses frames <= t); writes a predictions artifact for score");
  semloc::SmoothStageOptions o;
  semloc::bindOptions(cli, o);
  const std::string &predictions = o.predictions, &model_path = o.model, &method = o.method,
                    &manifest_path = o.manifest, &out = o.out;
  const semloc::SmoothGrid& grid = o.grid;
  const double& reset_gap = o.reset_gap;
  return cli.run(argc, argv, [&] {
    if (!std::filesystem::is_regular_file(predictions)) semloc::fail(predictions, "no such predictions file");
    if (!std::filesystem::is_regular_file(model_path)) semloc::fail(model_path, "no such model file");
    if (!manifest_path.empty() && !std::filesystem::is_regular_file(manifest_path))
      semloc::fail(manifest_path, "no such manifest file");
    const semloc::PredictionArtifact p = semloc::readPredictions(predictions);
    const semloc::Model model = semloc::readModel(model_path);
    const auto& info = model.info;
    if (p.classes.code != info.classes.code)
      semloc::fail(predictions, "class list " + classCodes(p.classes) + " differs from the model's " +
                                    classCodes(info.classes) + " (model " + model_path + ")");
    const int C = static_cast<int>(info.classes.size());
    // frame order (and restarts) from the timestamps: the manifest's, or
    // those the predictions' frames carry (an import with timestamps, e.g. TUM)
    const std::size_t n = p.frames.size();
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::vector<bool> resets;
    std::vector<std::optional<double>> ts(n);
    std::string ts_source;  // the file the timestamps come from ("" = none: the artifact's order)
    if (!manifest_path.empty()) {
      const semloc::Manifest m = semloc::loadManifest(manifest_path);
      std::map<std::string, std::optional<double>> when;
      try {
        for (const auto& f : m.sequence(p.sequence)) when.emplace(f.id, f.timestamp);
      } catch (const semloc::Error& e) {  // names the manifest already
        throw semloc::Error(std::string(e.what()) + " (the sequence of " + predictions + ")");
      }
      for (std::size_t i = 0; i < n; ++i) {
        auto it = when.find(p.frames.id[i]);
        if (it == when.end())
          semloc::fail(manifest_path, "sequence '" + p.sequence + "' has no frame '" + p.frames.id[i] +
                                          "' (frame " + std::to_string(i) + " of " + predictions + ")");
        ts[i] = it->second;
      }
      ts_source = manifest_path;
    } else if (!p.frames.timestamp.empty()) {
      for (std::size_t i = 0; i < n; ++i)
        if (!std::isnan(p.frames.timestamp[i])) ts[i] = p.frames.timestamp[i];
      ts_source = predictions;
    }
    if (!ts_source.empty()) {
      try {
        order = semloc::frameOrder(ts);
      } catch (const semloc::Error& e) {
        semloc::fail(ts_source, "sequence '" + p.sequence + "': " + e.what());
      }
      if (reset_gap > 0) {
        if (n > 0 && !ts[0])
          semloc::fail(ts_source, "--reset-gap needs timestamps, and sequence '" + p.sequence + "' has none");
        resets = semloc::resetsAtGaps(ts, order, reset_gap);
      }
    } else if (reset_gap > 0) {
      throw semloc::Error("--reset-gap needs timestamps: --manifest, or predictions whose frames carry them");
    }

    if (method == "hmm" && info.calibration && p.predictions.score_kind != semloc::kCalibratedKind)
      semloc::fail(predictions, "scores are '" + p.predictions.score_kind + "', but the model " + model_path +
                                    " calibrates its scores: were these predictions made with another model?");
    semloc::SmoothChoice choice;
    try {
      choice = semloc::chooseSmoothing(method, info, grid);
    } catch (const semloc::Error& e) {
      semloc::fail(model_path, e.what());
    }
    const auto& o = choice.options;
    semloc::PredictionArtifact s;
    static_cast<semloc::SequenceHeader&>(s) = static_cast<const semloc::SequenceHeader&>(p);
    s.classifier = p.classifier;
    try {
      s.predictions =
          semloc::smoothSequence(p.predictions, order, choice.filterMethod(), choice.transition, choice.initial, o, resets);
    } catch (const semloc::Error& e) {
      semloc::fail(predictions, e.what());
    }

    semloc::Json rows = semloc::Json::array();
    for (int i = 0; i < C; ++i)
      rows.push_back(std::vector<double>(choice.transition.begin() + i * C, choice.transition.begin() + (i + 1) * C));
    s.prov = semloc::Provenance{};
    s.prov.stage = "smooth";
    s.prov.params = {{"method", method},
                     {"temperature", info.calibration ? semloc::Json(info.calibration->fit.temperature) : semloc::Json()},
                     {"score_kind", p.predictions.score_kind},
                     {"tuned", choice.tuned},
                     {"passthrough", choice.passthrough},
                     {"cv", choice.cv},
                     {"reset_gap", reset_gap},
                     {"frame_order", ts_source.empty() ? std::string("as listed") : "timestamps of " + ts_source}};
    if (method == "hmm") {  // what the filter ran with (the window vote uses none of it)
      s.prov.params["emission"] = o.emission;
      s.prov.params["transition_model"] = o.transition;
      s.prov.params["prior"] = o.prior;
      s.prov.params["floor"] = o.floor;
      s.prov.params["transition"] = rows;
      s.prov.params["initial"] = choice.initial;
    }
    if (method == "window") s.prov.params["window"] = o.window;
    s.prov.inputs = semloc::Json::array({semloc::inputRecord(predictions), semloc::inputRecord(model_path)});
    if (!manifest_path.empty()) s.prov.inputs.push_back(semloc::inputRecord(manifest_path));

    std::size_t changed = 0, labelled = 0, before = 0, after = 0;
    for (std::size_t i = 0; i < n; ++i) {
      changed += p.predictions.label[i] != s.predictions.label[i];
      if (p.frames.label[i] >= 0) {
        ++labelled;
        before += p.frames.label[i] == p.predictions.label[i];
        after += p.frames.label[i] == s.predictions.label[i];
      }
    }
    std::size_t restarts = 0;
    for (bool r : resets) restarts += r;
    semloc::writePredictions(out, s);
    cli.report("method " + method + semloc::describeOptions(choice) + " over " + std::to_string(n) + " frames" +
               (resets.empty() ? "" : ", " + std::to_string(restarts) + " restart(s) at time gaps"));
    if (!choice.cv.is_null()) cli.report(semloc::describeCv(choice));
    cli.report("changed the label of " + std::to_string(changed) + " of " + std::to_string(n) + " frames");
    if (labelled)
      cli.report("accuracy " + fraction(before, labelled) + " -> " + fraction(after, labelled) + " on " +
                 std::to_string(labelled) + " labelled frames");
    else
      cli.report("no labelled frames: accuracy not computed");
    cli.report("wrote " + out);
  });
}
