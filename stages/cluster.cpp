// cluster: the dictionary of 3D words, k-means over the training descriptors.
#include "semloc/hash.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/stage.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("cluster", "Build a dictionary of K 3D words (k-means++ seeding, Lloyd iterations)\n"
                          "from the descriptors of a training sequence.");
  std::string descriptors, out;
  KMeansOptions o;
  auto& a = cli.app();
  a.add_option("--descriptors", descriptors, "descriptors artifact of the training sequence")->required();
  a.add_option("-k,--k", o.k, "dictionary size")->capture_default_str()->check(StageCli::decimal())->check(CLI::PositiveNumber);
  a.add_option("--seed", o.seed, "random seed (seeding and subsampling)")->capture_default_str()->check(StageCli::decimal());
  a.add_option("--max-iterations", o.max_iterations, "Lloyd iterations at most")->capture_default_str()->check(StageCli::decimal());
  a.add_option("--tolerance", o.tolerance, "stop when sum of squared centroid shifts <= this x mean variance of the data")
      ->capture_default_str();
  a.add_option("--max-samples", o.max_samples, "cluster a seeded subsample of at most this many descriptors (0 = all)")
      ->capture_default_str()->check(StageCli::decimal());
  a.add_option("--out", out, "dictionary artifact to write (.h5)")->required();
  auto& stream = cli.streamOptions();
  return cli.run(argc, argv, [&] {
    // K is the dictionary's k attribute (and its centroids' shape): one place
    Provenance prov{"cluster",
                    {{"seed", o.seed}, {"max_iterations", o.max_iterations}, {"tolerance", o.tolerance},
                     {"max_samples", o.max_samples}}};
    prov.inputs.push_back(inputRecord(descriptors));
    auto dict = buildDictionary(descriptors, o, prov, stream);
    writeDictionary(out, dict);
    cli.report("wrote " + out + ": k = " + std::to_string(dict.k) + ", dim " + std::to_string(dict.dim) + ", " +
               std::to_string(dict.samples) + " samples, " + std::to_string(dict.iterations) +
               " iterations, inertia " + std::to_string(dict.inertia));
  });
}
