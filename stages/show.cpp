// show: one frame drawn -> <frame>.png (image, keypoints by word, scores) and <frame>.ply (keypoints by word)
#include <iostream>
#include <string>

#include "semloc/error.hpp"
#include "semloc/localize.hpp"
#include "semloc/show.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("show",
               "Draw one frame: a PNG of its colour image rebuilt from the cloud, its keypoints coloured by\n"
               "the word their descriptor was assigned (nearest centroid, as the bow encoder assigns them;\n"
               "keypoints describe dropped: white crosses), the true class, the predicted class and the\n"
               "per-class scores as bars; and a binary PLY of the keypoints coloured by word (dropped: grey;\n"
               "property word, -1 when dropped). Files OUT_DIR/<frame>.png and .ply; one JSON line on stdout.\n"
               "A run's frame: --manifest --sequence --frame --keypoints --descriptors [--dictionary]\n"
               "[--predictions]. A live frame: --model [--dictionary] --cloud, classified by localize's\n"
               "Localizer (the answer localize prints; no true class).");
  ShowStageOptions o;
  bindOptions(cli, o);
  cli.threadsOption();
  return cli.run(argc, argv, [&] {
    const bool run = !o.manifest.empty() || !o.sequence.empty() || !o.frame.empty() || !o.keypoints.empty() ||
                     !o.descriptors.empty() || !o.predictions.empty();
    const bool live = !o.model.empty() || !o.cloud.empty();
    if (run == live)
      throw Error("give a run's frame (--manifest --sequence --frame --keypoints --descriptors) or a live one "
                  "(--model --cloud), not " + std::string(run ? "both" : "neither"));
    FrameShow s;
    if (run) {
      for (const auto& [v, flag] : {std::pair{&o.manifest, "--manifest"}, {&o.sequence, "--sequence"},
                                    {&o.frame, "--frame"}, {&o.keypoints, "--keypoints"},
                                    {&o.descriptors, "--descriptors"}})
        if (v->empty()) throw Error(std::string("a run's frame needs ") + flag);
      s = showFromRun({o.manifest, o.sequence, o.frame, o.keypoints, o.descriptors, o.dictionary, o.predictions});
    } else {
      if (o.model.empty() || o.cloud.empty()) throw Error("a live frame needs --model and --cloud");
      Localizer loc(loadTrainedRun(o.model, o.dictionary));
      s = showLive(loc.localize(o.cloud, true), loc.run());
    }
    writeFrameShow(s, o.out_dir);
    std::cout << s.summary.dump() << std::endl;
    std::cerr << "show: wrote " << s.summary["png"].get<std::string>() << " and " << s.summary["ply"].get<std::string>() << "\n";
  });
}
