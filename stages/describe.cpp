// describe: local 3D descriptors at the keypoints, or a global descriptor per frame.
#include "semloc/hash.hpp"
#include "semloc/normals.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("describe",
               "Compute 3D descriptors at the keypoints of every frame (local features), or one\n"
               "global descriptor per frame straight from the manifest (global features: esf).\n\n"
               "Features:\n" + FeatureRegistry::instance().describe() +
               "Normals (computed once per frame, shared by every feature; set with --normal-param):\n" +
               describeParams(normalParamSpecs()));
  DescribeStageOptions o;
  bindOptions(cli, o);
  const std::string &keypoints = o.keypoints, &manifest_path = o.manifest, &sequence = o.sequence,
                    &feature = o.feature, &out = o.out;
  const std::vector<std::string> &overrides = o.params, &normal_overrides = o.normal_params;
  auto& stream = cli.streamOptions();
  cli.shardOptions();
  return cli.run(argc, argv, [&] {
    const auto& info = FeatureRegistry::instance().get(feature);
    auto params = resolveParams(info.params, overrides, "feature " + feature);
    auto nparams = resolveParams(normalParamSpecs(), normal_overrides, "normals");
    checkNormalParams(nparams);
    cli.report("feature " + feature + " " + params.json().dump() + " normals " + nparams.json().dump());
    Json resolved = {{"feature_params", params.json()}, {"normal_params", nparams.json()}};
    if (info.make(params)->isGlobal()) {
      if (manifest_path.empty() || sequence.empty())
        throw Error("global feature " + feature + " needs --manifest and --sequence");
      auto m = loadManifest(manifest_path);
      resolved["sequence"] = sequence;
      Provenance prov = stageProvenance(cli.name(), o, resolved);
      prov.inputs.push_back(inputRecord(manifest_path));
      auto t = describeGlobal(m, sequence, feature, params, nparams, prov, out, stream);
      cli.report("wrote " + out + ": " + std::to_string(t.descriptors) + " global descriptors of dimension " +
                 std::to_string(info.make(params)->dim()) + " for " + std::to_string(t.frames) + " frames (" +
                 std::to_string(t.empty_frames) + " without) (" + formatSeconds(t.seconds) + ")");
      return;
    }
    if (keypoints.empty()) throw Error("local feature " + feature + " needs --keypoints");
    Camera camera;
    Provenance prov = stageProvenance(cli.name(), o, resolved);
    prov.inputs.push_back(inputRecord(keypoints));
    if (!manifest_path.empty()) {
      camera = loadManifest(manifest_path).camera;
      prov.inputs.push_back(inputRecord(manifest_path));
    }
    auto t = describeKeypoints(keypoints, camera, feature, params, nparams, prov, out, stream);
    cli.report("wrote " + out + ": " + std::to_string(t.descriptors) + " descriptors of dimension " +
               std::to_string(info.make(params)->dim()) + " (" + std::to_string(t.dropped) + " of " +
               std::to_string(t.keypoints) + " keypoints dropped) in " + std::to_string(t.frames) + " frames (" +
               formatSeconds(t.seconds) + ")");
    if (auto w = describeDropWarning(t, params); !w.empty()) cli.report(w);
  });
}
