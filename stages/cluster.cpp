// cluster: the dictionary of 3D words, k-means over the training descriptors.
#include "semloc/hash.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("cluster", "Build a dictionary of K 3D words (k-means++ seeding, Lloyd iterations)\n"
                          "from the descriptors of a training sequence.");
  ClusterStageOptions o;
  bindOptions(cli, o);
  auto& stream = cli.streamOptions();
  return cli.run(argc, argv, [&] {
    Provenance prov = stageProvenance(cli.name(), o);
    prov.inputs.push_back(inputRecord(o.descriptors));
    auto dict = buildDictionary(o.descriptors, o.kmeans, prov, stream);
    writeDictionary(o.out, dict);
    cli.report("wrote " + o.out + ": k = " + std::to_string(dict.k) + ", dim " + std::to_string(dict.dim) + ", " +
               std::to_string(dict.samples) + " samples, " + std::to_string(dict.iterations) +
               " iterations, inertia " + std::to_string(dict.inertia));
  });
}
