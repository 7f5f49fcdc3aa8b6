// classify: apply a model artifact to a histograms artifact -> predictions artifact
#include <filesystem>

#include "semloc/error.hpp"
#include "semloc/hash.hpp"
#include "semloc/metrics.hpp"
#include "semloc/model.hpp"
#include "semloc/schema.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  semloc::StageCli cli("classify", "Predict the class of every frame of a histograms artifact with a model");
  semloc::ClassifyStageOptions o;
  semloc::bindOptions(cli, o);
  const std::string &model_path = o.model, &out = o.out;
  const std::vector<std::string>& histograms = o.histograms;
  auto& stream = cli.streamOptions();
  return cli.run(argc, argv, [&] {
    if (!std::filesystem::is_regular_file(model_path)) semloc::fail(model_path, "no such model file");
    for (const auto& h : histograms)
      if (!std::filesystem::is_regular_file(h)) semloc::fail(h, "no such histograms file");
    const semloc::Model model = semloc::readModel(model_path);
    semloc::Provenance prov = semloc::stageProvenance(cli.name(), o,
                                                      {{"classifier", model.info.classifier},
                                                       {"classifier_params", model.info.classifier_params},
                                                       {"fit_info", model.info.fit_info}});
    prov.inputs = semloc::Json::array({semloc::inputRecord(model_path)});
    for (const auto& h : histograms) prov.inputs.push_back(semloc::inputRecord(h));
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
