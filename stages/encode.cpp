// encode: one row per frame against a dictionary: a Bag-of-Words histogram
// (default), or another encoder's encoding, optionally over a spatial pyramid.
#include "semloc/hash.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("encode", "Encode every frame's descriptors against a dictionary into one row per frame (labels\n"
                         "carried along): by default bow, each descriptor assigned to its nearest word and the\n"
                         "counts L1-normalized. --pyramid encodes the cells of a spatial pyramid (the keypoints'\n"
                         "pixels, from --keypoints) and concatenates them (docs/encoders.md).\n\n"
                         "Encoders:\n" + EncoderRegistry::instance().describe());
  EncodeStageOptions o;
  bindOptions(cli, o);
  auto& stream = cli.streamOptions();
  cli.shardOptions();
  return cli.run(argc, argv, [&] {
    const auto enc = EncodingSpec::make(o.encoder, o.params, o.pyramid);
    auto dict = readDictionary(o.dictionary);
    Json resolved = Json::object();
    if (!enc.plain()) {
      resolved["encoding"] = enc.toJson();
      cli.report("encoding " + enc.toJson().dump());
    }
    Provenance prov = stageProvenance(cli.name(), o, resolved);
    prov.inputs.push_back(inputRecord(o.descriptors));
    prov.inputs.push_back(inputRecord(o.dictionary));
    if (!enc.pyramid.none()) prov.inputs.push_back(inputRecord(o.keypoints));
    auto t = encodeHistograms(o.descriptors, dict, prov, o.out, stream, enc, o.keypoints);
    cli.report("wrote " + o.out + ": " + std::to_string(t.frames) +
               (enc.plain() ? " histograms of " + std::to_string(dict.k) + " words"
                            : " rows of encoder " + enc.encoder + ", pyramid " + enc.pyramid.str()) +
               " from " + std::to_string(t.descriptors) + " descriptors (" + std::to_string(t.empty_frames) +
               " frames without descriptors) (" + formatSeconds(t.seconds) + ")");
  });
}
