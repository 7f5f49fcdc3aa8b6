// train: fit a classifier on a labelled histograms artifact -> model artifact
#include <filesystem>

#include "semloc/error.hpp"
#include "semloc/hash.hpp"
#include "semloc/model.hpp"
#include "semloc/plugins.hpp"
#include "semloc/schema.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  semloc::StageCli cli("train", "Fit a classifier on the histograms of a labelled training sequence");
  semloc::TrainStageOptions o;
  semloc::bindOptions(cli, o);
  cli.threadsOption();
  cli.app().footer("Classifiers and their --param KEY=VALUE (default):\n" +
                   semloc::ClassifierRegistry::instance().describe());
  return cli.run(argc, argv, [&] {
    if (!std::filesystem::is_regular_file(o.histograms)) semloc::fail(o.histograms, "no such histograms file");
    const auto p = semloc::resolveClassifierParams(o.classifier, o.params, o.seed);
    const semloc::HistogramSet h = semloc::readHistograms(o.histograms);
    semloc::Provenance prov = semloc::stageProvenance(cli.name(), o, {{"classifier_params", p.json()}});
    prov.inputs = semloc::Json::array({semloc::inputRecord(o.histograms)});
    auto model = semloc::trainModel(h, o.histograms, o.classifier, p, prov, o.calibration_folds);
    semloc::writeModel(o.out, model.info, *model.classifier);
    cli.report("fit " + o.classifier + " on " + std::to_string(h.frames.size()) + " frames of dimension " +
               std::to_string(h.histograms.cols) + ": " + model.info.fit_info.dump());
    if (const auto& cal = model.info.calibration; cal && cal->folds > 0)
      cli.report("calibration: " + std::to_string(cal->folds) + " contiguous blocks, temperature " +
                 std::to_string(cal->fit.temperature) + " on " + cal->raw_kind + " scores (" +
                 std::to_string(cal->fit.rows) + " out-of-fold frames of classes their fold had seen; mean NLL " +
                 std::to_string(cal->fit.nll_at_1) + " at T = 1 -> " + std::to_string(cal->fit.nll) + ")");
    cli.report("wrote " + o.out);
  });
}
