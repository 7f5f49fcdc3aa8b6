// validate: k-fold cross-validation within one sequence -> validation.json
// Folds: --split blocks (default; contiguous runs of frames, see
// semloc/validation.hpp for why) or --split random (stratified, seeded).
#include <filesystem>
#include <iostream>
#include <optional>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/hash.hpp"
#include "semloc/model.hpp"
#include "semloc/plugins.hpp"
#include "semloc/schema.hpp"
#include "semloc/stage.hpp"
#include "semloc/validation.hpp"

int main(int argc, char** argv) {
  semloc::StageCli cli("validate",
                       "k-fold cross-validation of a classifier within one labelled sequence: per-fold and mean "
                       "accuracy and balanced accuracy. The folds are contiguous blocks of frames by default: "
                       "neighbouring frames of a walk are near duplicates, so random folds leak them into training "
                       "and overstate accuracy (--split random gives stratified, seeded folds)");
  std::string histograms, classifier, out, split = "blocks";
  int folds = 5;
  std::uint64_t seed = 1;
  cli.app().add_option("--histograms", histograms, "histograms artifact (.h5) of one labelled sequence")->required();
  cli.app().add_option("--classifier", classifier, "classifier plug-in (see below)")->required();
  auto& params = cli.paramOption("--param", "classifier parameter KEY=VALUE (repeatable; see below)");
  cli.app().add_option("--folds", folds, "number of folds (>= 2)")->capture_default_str();
  cli.app()
      .add_option("--split", split,
                  "folds: blocks (contiguous runs of frames in sequence order, fold of frame i = "
                  "floor(i * folds / n)) | random (stratified by class, seeded by --seed); the svm's own grid-search "
                  "folds are its --param cv_split")
      ->check(CLI::IsMember({"blocks", "random"}))
      ->capture_default_str();
  auto* seed_opt =
      cli.app()
          .add_option("--seed", seed,
                      "seed of the folds with --split random (when given, also the classifier's seed parameter)")
          ->capture_default_str();
  cli.app().add_option("--out", out, "validation report (.json) to write")->required();
  cli.threadsOption();
  cli.app().footer("Classifiers and their --param KEY=VALUE (default):\n" +
                   semloc::ClassifierRegistry::instance().describe());
  return cli.run(argc, argv, [&] {
    if (!std::filesystem::is_regular_file(histograms)) semloc::fail(histograms, "no such histograms file");
    const auto p = semloc::resolveClassifierParams(
        classifier, params, seed_opt->count() ? std::optional<std::uint64_t>(seed) : std::nullopt);
    const semloc::HistogramSet h = semloc::readHistograms(histograms);
    semloc::requireLabels(h, histograms);
    semloc::ValidationResult r;
    try {
      r = semloc::crossValidate(h.histograms, h.frames.label, static_cast<int>(h.classes.size()), classifier, p,
                                folds, split, seed);
    } catch (const semloc::Error& e) {
      semloc::fail(histograms, e.what());
    }
    semloc::Json j = r.toJson(h.classes);
    j["sequence"] = h.sequence;
    j["encoding"] = h.encoding;
    j["feature"] = h.feature;
    j["detector"] = h.detector;
    j["inputs"] = semloc::Json::array({semloc::inputRecord(histograms)});
    j["options"] = cli.optionsJson();
    semloc::writeFileAtomic(out, j.dump(2) + "\n");
    for (std::size_t f = 0; f < r.fold.size(); ++f)
      cli.report("fold " + std::to_string(f) + ": train " + std::to_string(r.fold[f].train) + ", test " +
                 std::to_string(r.fold[f].test) + ", accuracy " + std::to_string(r.fold[f].accuracy) +
                 ", balanced accuracy " + std::to_string(r.fold[f].balanced_accuracy));
    cli.report("mean accuracy " + std::to_string(r.mean_accuracy) + " (std " + std::to_string(r.std_accuracy) +
               "), mean balanced accuracy " + std::to_string(r.mean_balanced_accuracy) + " over " +
               std::to_string(folds) + " folds (" + split + ")");
    cli.report("wrote " + out);
  });
}
