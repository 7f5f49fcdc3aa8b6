// smooth: temporal smoothing of a predictions artifact -> predictions artifact (same schema, for score)
#include <cstdio>
#include <filesystem>

#include "semloc/error.hpp"
#include "semloc/hash.hpp"
#include "semloc/model.hpp"
#include "semloc/schema.hpp"
#include "semloc/smooth.hpp"
#include "semloc/smooth_run.hpp"
#include "semloc/stage_options.hpp"

namespace {

std::string fraction(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", v);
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
    semloc::SmoothedPredictions r =
        semloc::smoothPredictions(p, predictions, info, model_path, manifest_path, method, reset_gap, grid);
    const int C = static_cast<int>(info.classes.size());
    const std::size_t n = p.frames.size();
    const semloc::SmoothChoice& choice = r.choice;
    const std::string& ts_source = r.timing.source;
    const auto& o = choice.options;
    semloc::PredictionArtifact& s = r.smoothed;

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

    semloc::writePredictions(out, s);
    cli.report("method " + method + semloc::describeOptions(choice) + " over " + std::to_string(n) + " frames" +
               (r.timing.resets.empty() ? "" : ", " + std::to_string(r.timing.restarts) + " restart(s) at time gaps"));
    if (!choice.cv.is_null()) cli.report(semloc::describeCv(choice));
    cli.report("changed the label of " + std::to_string(r.changed) + " of " + std::to_string(n) + " frames");
    if (r.before)
      cli.report("accuracy " + fraction(r.before->accuracy) + " -> " + fraction(r.after->accuracy) + " on " +
                 std::to_string(r.before->n_frames) + " labelled frames");
    else
      cli.report("no labelled frames: accuracy not computed");
    cli.report("wrote " + out);
  });
}
