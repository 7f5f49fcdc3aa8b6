// classify: apply a model artifact to a histograms artifact -> predictions artifact
#include <filesystem>

#include "semloc/error.hpp"
#include "semloc/hash.hpp"
#include "semloc/metrics.hpp"
#include "semloc/model.hpp"
#include "semloc/schema.hpp"
#include "semloc/stage.hpp"

int main(int argc, char** argv) {
  semloc::StageCli cli("classify", "Predict the class of every frame of a histograms artifact with a model");
  std::string model_path, histograms, out;
  cli.app().add_option("--model", model_path, "model artifact (.h5) from train")->required();
  cli.app().add_option("--histograms", histograms, "histograms artifact (.h5) of the test sequence")->required();
  cli.app().add_option("--out", out, "predictions artifact (.h5) to write")->required();
  auto& stream = cli.streamOptions();
  return cli.run(argc, argv, [&] {
    if (!std::filesystem::is_regular_file(model_path)) semloc::fail(model_path, "no such model file");
    if (!std::filesystem::is_regular_file(histograms)) semloc::fail(histograms, "no such histograms file");
    const semloc::Model model = semloc::readModel(model_path);
    semloc::Provenance prov;
    prov.stage = "classify";
    prov.params = {{"classifier", model.info.classifier},
                   {"classifier_params", model.info.classifier_params},
                   {"fit_info", model.info.fit_info}};
    prov.inputs = semloc::Json::array({semloc::inputRecord(model_path), semloc::inputRecord(histograms)});
    semloc::classifySequence(model, model_path, histograms, prov, out, stream);
    const auto p = semloc::readPredictions(out);  // labels and predictions only: O(frames)
    const auto m = semloc::labelledMetrics(p.frames.label, p.predictions.label, p.classes.size());
    std::string acc = m ? ", accuracy " + std::to_string(m->accuracy) + " on " + std::to_string(m->n_frames) +
                              " labelled frames"
                        : "";
    cli.report("classified " + std::to_string(p.frames.size()) + " frames with " + model.info.classifier + acc);
    cli.report("wrote " + out);
  });
}
