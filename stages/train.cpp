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
    prov.params = {{"classifier", classifier}, {"classifier_params", p.json()}};
    prov.inputs = semloc::Json::array({semloc::inputRecord(histograms)});
    auto model = semloc::trainModel(h, histograms, classifier, p, prov);
    semloc::writeModel(out, model.info, *model.classifier);
    cli.report("fit " + classifier + " on " + std::to_string(h.frames.size()) + " frames of dimension " +
               std::to_string(h.histograms.cols) + ": " + model.info.fit_info.dump());
    cli.report("wrote " + out);
  });
}
