// detect: 3D keypoints in every frame of one sequence of a manifest.
#include "semloc/hash.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("detect", "Detect 3D keypoints in every frame of a manifest's sequence.\n\nDetectors:\n" +
                             DetectorRegistry::instance().describe());
  DetectStageOptions o;
  bindOptions(cli, o);
  auto& stream = cli.streamOptions();
  cli.shardOptions();
  return cli.run(argc, argv, [&] {
    auto params = resolveParams(DetectorRegistry::instance().get(o.detector).params, o.params, "detector " + o.detector);
    cli.report("detector " + o.detector + " " + params.json().dump());
    auto m = loadManifest(o.manifest);
    Provenance prov = stageProvenance(cli.name(), o, {{"detector_params", params.json()}});
    prov.inputs.push_back(inputRecord(o.manifest));
    auto t = detectSequence(m, o.sequence, o.detector, params, prov, o.out, stream);
    cli.report("wrote " + o.out + ": " + std::to_string(t.keypoints) + " keypoints in " + std::to_string(t.frames) +
               " frames (" + formatSeconds(t.seconds) + ")");
  });
}
