// train: fit a classifier on a labelled histograms artifact -> model artifact
#include <filesystem>
#include <iostream>
#include <optional>

#include "semloc/error.hpp"
#include "semloc/hash.hpp"
#include "semloc/model.hpp"
#include "semloc/plugins.hpp"
#include "semloc/schema.hpp"
#include "semloc/stage.hpp"

int main(int argc, char** argv) {
  semloc::StageCli cli("train", "Fit a classifier on the histograms of a labelled training sequence");
  std::string histograms, classifier, out;
  std::uint64_t seed = 0;
  cli.app().add_option("--histograms", histograms, "histograms artifact (.h5) from encode or describe (global)")
      ->required();
  cli.app().add_option("--classifier", classifier, "classifier plug-in (see below)")->required();
  auto& params = cli.paramOption("--param", "classifier parameter KEY=VALUE (repeatable; see below)");
  cli.app().add_option("--out", out, "model artifact (.h5) to write")->required();
  auto* seed_opt = cli.app().add_option("--seed", seed, "sets the classifier's seed parameter (svm: CV folds)");
  int calibration_folds = 5;
  cli.app()
      .add_option("--calibration-folds", calibration_folds,
                  "contiguous blocks of the training walk whose out-of-fold predictions calibrate the scores "
                  "(temperature) and tune smoothing; 0 = none (the classifier's own scores)")
      ->check(semloc::StageCli::nonNegative())
      ->capture_default_str();
  cli.threadsOption();
  cli.app().footer("Classifiers and their --param KEY=VALUE (default):\n" +
                   semloc::ClassifierRegistry::instance().describe());
  return cli.run(argc, argv, [&] {
    if (!std::filesystem::is_regular_file(histograms)) semloc::fail(histograms, "no such histograms file");
    const auto p = semloc::resolveClassifierParams(
        classifier, params, seed_opt->count() ? std::optional<std::uint64_t>(seed) : std::nullopt);
    const semloc::HistogramSet h = semloc::readHistograms(histograms);
    semloc::Provenance prov;
    prov.stage = "train";
    if (calibration_folds == 1) throw semloc::Error("--calibration-folds must be 0 (none) or at least 2, got 1");
    prov.params = {{"classifier", classifier}, {"classifier_params", p.json()}, {"calibration_folds", calibration_folds}};
    prov.inputs = semloc::Json::array({semloc::inputRecord(histograms)});
    auto model = semloc::trainModel(h, histograms, classifier, p, prov, calibration_folds);
    semloc::writeModel(out, model.info, *model.classifier);
    cli.report("fit " + classifier + " on " + std::to_string(h.frames.size()) + " frames of dimension " +
               std::to_string(h.histograms.cols) + ": " + model.info.fit_info.dump());
    if (const auto& cal = model.info.calibration; cal && cal->folds > 0)
      cli.report("calibration: " + std::to_string(cal->folds) + " contiguous blocks, temperature " +
                 std::to_string(cal->fit.temperature) + " on " + cal->raw_kind + " scores (" +
                 std::to_string(cal->fit.rows) + " out-of-fold frames of classes their fold had seen; mean NLL " +
                 std::to_string(cal->fit.nll_at_1) + " at T = 1 -> " + std::to_string(cal->fit.nll) + ")");
    cli.report("wrote " + out);
  });
}
