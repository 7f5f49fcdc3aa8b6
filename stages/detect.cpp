// detect: 3D keypoints in every frame of one sequence of a manifest.
#include "semloc/hash.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/stage.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("detect", "Detect 3D keypoints in every frame of a manifest's sequence.\n\nDetectors:\n" +
                             DetectorRegistry::instance().describe());
  std::string manifest_path, sequence, detector = "us", out;
  auto& a = cli.app();
  a.add_option("--manifest", manifest_path, "dataset manifest (JSON)")->required();
  a.add_option("--sequence", sequence, "sequence name in the manifest")->required();
  a.add_option("--detector", detector, "keypoint detector (see above)")->capture_default_str();
  a.add_option("--out", out, "keypoints artifact to write (.h5)")->required();
  auto& overrides = cli.paramOption("--param", "detector parameter, repeatable (see above)");
  auto& stream = cli.streamOptions();
  cli.shardOptions();
  return cli.run(argc, argv, [&] {
    auto params = resolveParams(DetectorRegistry::instance().get(detector).params, overrides, "detector " + detector);
    cli.report("detector " + detector + " " + params.json().dump());
    auto m = loadManifest(manifest_path);
    Provenance prov{"detect", {{"sequence", sequence}, {"detector", detector}, {"detector_params", params.json()}}};
    prov.inputs.push_back(inputRecord(manifest_path));
    auto t = detectSequence(m, sequence, detector, params, prov, out, stream);
    cli.report("wrote " + out + ": " + std::to_string(t.keypoints) + " keypoints in " + std::to_string(t.frames) +
               " frames (" + formatSeconds(t.seconds) + ")");
  });
}
