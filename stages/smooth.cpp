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
    const std::size_t n = p.frames.size();
    const semloc::SmoothChoice& choice = r.choice;
    semloc::PredictionArtifact& s = r.smoothed;
    s.prov = semloc::stageProvenance(cli.name(), o, semloc::smoothParams(r, p, info, method, reset_gap));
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
