// fuse: late fusion: several models' calibrated predictions of the same frames
// -> one predictions artifact (weighted geometric mean, weights chosen on the
// models' out-of-fold training predictions; semloc/late_fusion.hpp)
#include <filesystem>

#include "semloc/error.hpp"
#include "semloc/hash.hpp"
#include "semloc/late_fusion.hpp"
#include "semloc/metrics.hpp"
#include "semloc/model.hpp"
#include "semloc/schema.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  semloc::StageCli cli("fuse",
                       "Late fusion: the calibrated predictions of several models for the same frames combined\n"
                       "by a weighted geometric mean, the weights chosen on the models' out-of-fold training\n"
                       "predictions (docs/fusion.md)");
  semloc::FuseStageOptions o;
  semloc::bindOptions(cli, o);
  return cli.run(argc, argv, [&] {
    const auto grid = o.weightGrid();
    for (const auto& f : o.predictions)
      if (!std::filesystem::is_regular_file(f)) semloc::fail(f, "no such predictions file");
    for (const auto& f : o.models)
      if (!std::filesystem::is_regular_file(f)) semloc::fail(f, "no such model file");
    std::vector<semloc::PredictionArtifact> p;
    std::vector<semloc::ModelInfo> m;
    std::vector<std::string> hashes;
    semloc::Json inputs = semloc::Json::array();
    for (const auto& f : o.predictions) {
      p.push_back(semloc::readPredictions(f));
      inputs.push_back(semloc::inputRecord(f));
    }
    for (const auto& f : o.models) {
      m.push_back(semloc::readModel(f).info);
      inputs.push_back(semloc::inputRecord(f));
      hashes.push_back(inputs.back()["xxh3_64"].get<std::string>());
    }
    auto r = semloc::lateFusion(p, o.predictions, m, o.models, hashes, grid);
    semloc::Json resolved = r.toJson();
    resolved["weight_grid"] = grid;
    r.fused.prov = semloc::stageProvenance(cli.name(), o, resolved);
    r.fused.prov.inputs = inputs;
    semloc::writePredictions(o.out, r.fused);
    std::string w;
    for (std::size_t k = 0; k < r.weights.size(); ++k)
      w += (k ? ", " : "") + m[k].feature + " " + std::to_string(r.weights[k]);
    cli.report("weights by out-of-fold training accuracy " + std::to_string(r.oof_accuracy) + " (mean log-likelihood " +
               std::to_string(r.oof_log_likelihood) + "): " + w);
    const auto& f = r.fused;
    const auto acc = semloc::labelledMetrics(f.frames.label, f.predictions.label, f.classes.size());
    cli.report("fused " + std::to_string(f.frames.size()) + " frames of " + std::to_string(p.size()) + " models" +
               (acc ? ", accuracy " + std::to_string(acc->accuracy) + " on " + std::to_string(acc->n_frames) +
                          " labelled frames"
                    : ""));
    cli.report("wrote " + o.out);
  });
}
