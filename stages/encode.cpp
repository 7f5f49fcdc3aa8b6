// encode: one Bag-of-Words histogram per frame against a dictionary.
#include "semloc/hash.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("encode", "Assign every descriptor of a frame to its nearest word and write one\n"
                         "L1-normalized histogram per frame (labels carried along).");
  EncodeStageOptions o;
  bindOptions(cli, o);
  auto& stream = cli.streamOptions();
  cli.shardOptions();
  return cli.run(argc, argv, [&] {
    auto dict = readDictionary(o.dictionary);
    Provenance prov = stageProvenance(cli.name(), o);
    prov.inputs.push_back(inputRecord(o.descriptors));
    prov.inputs.push_back(inputRecord(o.dictionary));
    auto t = encodeHistograms(o.descriptors, dict, prov, o.out, stream);
    cli.report("wrote " + o.out + ": " + std::to_string(t.frames) + " histograms of " + std::to_string(dict.k) +
               " words from " + std::to_string(t.descriptors) + " descriptors (" + std::to_string(t.empty_frames) +
               " frames without descriptors) (" + formatSeconds(t.seconds) + ")");
  });
}
