// cluster: the dictionary of 3D words, k-means over the training descriptors.
#include "semloc/hash.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("cluster", "Build a dictionary of K 3D words (k-means++ seeding, Lloyd iterations)\n"
                          "from the descriptors of a training sequence; with --gmm also a\n"
                          "diagonal Gaussian mixture fitted by EM from it (the fisher encoder's).");
  ClusterStageOptions o;
  bindOptions(cli, o);
  auto& stream = cli.streamOptions();
  return cli.run(argc, argv, [&] {
    Provenance prov = stageProvenance(cli.name(), o, o.gmmRecord());
    prov.inputs.push_back(inputRecord(o.descriptors));
    auto dict = buildDictionary(o.descriptors, o.kmeans, prov, stream, o.gmmOptions());
    writeDictionary(o.out, dict);
    std::string gmm;
    if (dict.gmm)
      gmm = "; GMM: " + std::to_string(dict.gmm->iterations) + " EM iterations" +
            (dict.gmm->converged ? " (converged)" : "") + ", log-likelihood " +
            std::to_string(dict.gmm->log_likelihood) + " per sample";
    cli.report("wrote " + o.out + ": k = " + std::to_string(dict.k) + ", dim " + std::to_string(dict.dim) + ", " +
               std::to_string(dict.samples) + " samples, " + std::to_string(dict.iterations) +
               " iterations, inertia " + std::to_string(dict.inertia) + gmm);
  });
}
