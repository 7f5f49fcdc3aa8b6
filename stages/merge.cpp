// merge: the frame shards of one artifact (detect, describe or encode run
// with --frames/--shard), joined in frame order into the artifact the unsharded
// stage writes, byte for byte.
#include "semloc/pipeline.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("merge",
               "Join the frame shards of one keypoints, descriptors or histograms artifact\n"
               "(given in frame order) into the file the unsharded stage writes, byte for byte.\n"
               "The shards must come from one stage run (same options and inputs) and cover the\n"
               "sequence without gap or overlap.");
  MergeStageOptions o;
  bindOptions(cli, o);
  auto& stream = cli.streamOptions();
  return cli.run(argc, argv, [&] {
    auto t = mergeShards(o.shards, o.out, stream);
    cli.report("wrote " + o.out + ": " + std::to_string(t.frames) + " frames from " + std::to_string(o.shards.size()) +
               " shards (" + std::to_string(t.keypoints) + " keypoints, " + std::to_string(t.descriptors) +
               " descriptors) (" + formatSeconds(t.seconds) + ")");
  });
}
