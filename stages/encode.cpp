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
  auto& stream = cli.streamOptions();
  cli.shardOptions();
  return cli.run(argc, argv, [&] {
    auto dict = readDictionary(dictionary);
    Provenance prov{"encode", Json::object()};  // K is the histograms' dim attribute, from the dictionary
    prov.inputs.push_back(inputRecord(descriptors));
    prov.inputs.push_back(inputRecord(dictionary));
    auto t = encodeHistograms(descriptors, dict, prov, out, stream);
    cli.report("wrote " + out + ": " + std::to_string(t.frames) + " histograms of " + std::to_string(dict.k) +
               " words from " + std::to_string(t.descriptors) + " descriptors (" + std::to_string(t.empty_frames) +
               " frames without descriptors) (" + formatSeconds(t.seconds) + ")");
  });
}
