// smooth: temporal smoothing of a predictions artifact -> predictions artifact (same schema, for score)
#include <cstdio>
#include <filesystem>

#include "semloc/error.hpp"
#include "semloc/hash.hpp"
#include "semloc/model.hpp"
#include "semloc/schema.hpp"
#include "semloc/smooth.hpp"
#include "semloc/smooth_run.hpp"
#include "semloc/stage.hpp"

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
  std::string predictions, model_path, method, manifest_path, out;
  double reset_gap = 0.0;
  cli.app().add_option("--predictions", predictions, "predictions artifact (.h5) from classify")->required();
  cli.app()
      .add_option("--model", model_path,
                  "model artifact (.h5) the predictions were made with (its training labels and out-of-fold scores)")
      ->required();
  cli.app()
      .add_option("--method", method,
                  "hmm: causal forward filter of a Markov chain of rooms over the calibrated scores; window: "
                  "majority of the last --window raw labels; none: copy")
      ->required()
      ->check(CLI::IsMember({"hmm", "window", "none"}));
  const semloc::SmoothGrid& grid = cli.smoothGridOptions();
  cli.app().add_option("--manifest", manifest_path,
                       "manifest: order the frames by their \"timestamp\" (none: by the timestamps the predictions' "
                       "frames carry, if any, else their order)");
  cli.app()
      .add_option("--reset-gap", reset_gap,
                  "restart the filter where consecutive timestamps differ by more than this many seconds "
                  "(0 = never; needs timestamps: --manifest's, or the predictions' frames')")
      ->check(semloc::StageCli::finiteNonNegative())
      ->capture_default_str();
  cli.app().add_option("--out", out, "smoothed predictions artifact (.h5) to write")->required();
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
