// validate: k-fold cross-validation within one sequence -> validation.json
// Folds: --split blocks (default; contiguous runs of frames, see
// semloc/validation.hpp for why) or --split random (stratified, seeded).
#include <filesystem>

#include "semloc/error.hpp"
#include "semloc/files.hpp"
#include "semloc/hash.hpp"
#include "semloc/model.hpp"
#include "semloc/plugins.hpp"
#include "semloc/schema.hpp"
#include "semloc/stage_options.hpp"
#include "semloc/validation.hpp"

int main(int argc, char** argv) {
  semloc::StageCli cli("validate",
                       "k-fold cross-validation of a classifier within one labelled sequence: per-fold and mean "
                       "accuracy and balanced accuracy. The folds are contiguous blocks of frames by default: "
                       "neighbouring frames of a walk are near duplicates, so random folds leak them into training "
                       "and overstate accuracy (--split random gives stratified, seeded folds)");
  semloc::ValidateStageOptions o;
  semloc::bindOptions(cli, o);
  cli.threadsOption();
  cli.app().footer("Classifiers and their --param KEY=VALUE (default):\n" +
                   semloc::ClassifierRegistry::instance().describe());
  return cli.run(argc, argv, [&] {
    if (!std::filesystem::is_regular_file(o.histograms)) semloc::fail(o.histograms, "no such histograms file");
    const auto p = semloc::resolveClassifierParams(o.classifier, o.params, o.seed);
    const semloc::HistogramSet h = semloc::readHistograms(o.histograms);
    semloc::requireLabels(h, o.histograms);
    semloc::ValidationResult r;
    try {
      r = semloc::crossValidate(h.histograms, h.frames.label, static_cast<int>(h.classes.size()), o.classifier, p,
                                o.folds, o.split, o.foldSeed());
    } catch (const semloc::Error& e) {
      semloc::fail(o.histograms, e.what());
    }
    semloc::Json j = r.toJson(h.classes);
    j["sequence"] = h.sequence;
    j["encoding"] = h.encoding;
    j["feature"] = h.feature;
    j["detector"] = h.detector;
    j["inputs"] = semloc::Json::array({semloc::inputRecord(o.histograms)});
    j["options"] = cli.optionsJson();
    semloc::writeFileAtomic(o.out, j.dump(2) + "\n");
    for (std::size_t f = 0; f < r.fold.size(); ++f)
      cli.report("fold " + std::to_string(f) + ": train " + std::to_string(r.fold[f].train) + ", test " +
                 std::to_string(r.fold[f].test) + ", accuracy " + std::to_string(r.fold[f].accuracy) +
                 ", balanced accuracy " + std::to_string(r.fold[f].balanced_accuracy));
    cli.report("mean accuracy " + std::to_string(r.mean_accuracy) + " (std " + std::to_string(r.std_accuracy) +
               "), mean balanced accuracy " + std::to_string(r.mean_balanced_accuracy) + " over " +
               std::to_string(o.folds) + " folds (" + o.split + ")");
    cli.report("wrote " + o.out);
  });
}
