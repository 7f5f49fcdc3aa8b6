// encode: one Bag-of-Words histogram per frame against a dictionary.
#include "semloc/hash.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/stage.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("encode", "Assign every descriptor of a frame to its nearest word and write one\n"
                         "L1-normalized histogram per frame (labels carried along).");
  std::string descriptors, dictionary, out;
  auto& a = cli.app();
  a.add_option("--descriptors", descriptors, "descriptors artifact of a sequence")->required();
  a.add_option("--dictionary", dictionary, "dictionary artifact from cluster")->required();
  a.add_option("--out", out, "histograms artifact to write (.h5)")->required();
  cli.threadsOption();
  return cli.run(argc, argv, [&] {
    auto d = readDescriptors(descriptors);
    auto dict = readDictionary(dictionary);
    if (d.dim != dict.dim || d.feature != dict.feature)
      fail(dictionary, "is a dictionary of " + dict.feature + " (dim " + std::to_string(dict.dim) + ") but " +
                           descriptors + " holds " + d.feature + " (dim " + std::to_string(d.dim) + ")");
    Provenance prov{"encode", {{"k", dict.k}}};
    prov.inputs.push_back(inputRecord(descriptors));
    prov.inputs.push_back(inputRecord(dictionary));
    auto h = encodeHistograms(d, dict, prov);
    std::size_t empty = 0;
    for (auto c : h.descriptors) empty += c == 0;
    writeHistograms(out, h);
    cli.report("wrote " + out + ": " + std::to_string(h.histograms.rows) + " histograms of " +
               std::to_string(h.histograms.cols) + " words (" + std::to_string(empty) + " frames without descriptors)");
  });
}
