// bench-frame: one frame, in one process, the way a robot keeps semloc
// loaded: read the PCD, compute the normals and the feature at the frame's us
// keypoints, with 1 and then 2 threads (best of --runs each, alternating).
//
//   bench-frame FRAME.pcd FEATURE [SURFACE_VOXEL] [RUNS]
//
// SURFACE_VOXEL "-": the feature's defaults (for features without that
// parameter: narf, esf).
//
// Prints one line: "feature=F surface_voxel=V keypoints=N one=S1 two=S2" (wall
// seconds of read + normals + describe).
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "semloc/cloud.hpp"
#include "semloc/normals.hpp"
#include "semloc/plugins.hpp"
#include "bench_clock.hpp"

using bench::now;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench-frame FRAME.pcd FEATURE [SURFACE_VOXEL] [RUNS]\n");
    return 2;
  }
  try {
    using namespace semloc;
    const std::string path = argv[1], feature = argv[2], voxel = argc > 3 ? argv[3] : "0.01";
    const int runs = argc > 4 ? std::max(1, std::atoi(argv[4])) : 5;
    const auto frame = loadFrame(path);
    const auto& di = DetectorRegistry::instance().get("us");
    const auto kps = di.make(resolveParams(di.params, {}, "us"))->detect(frame);
    const auto& fi = FeatureRegistry::instance().get(feature);
    const Params fp = resolveParams(fi.params, voxel == "-" ? std::vector<std::string>{} : std::vector<std::string>{"surface_voxel=" + voxel}, feature);
    const Params np = resolveParams(normalParamSpecs(), {}, "normals");
    double best[3] = {1e30, 1e30, 1e30};
    for (int r = 0; r < runs; ++r)
      for (int threads : {1, 2}) {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
        auto f = fi.make(fp);
        f->prepare();
        const double a = now();
        const auto fr = loadFrame(path);
        const auto normals = f->needsNormals() ? computeNormals(fr, np) : std::make_shared<Normals>();
        const auto out = f->compute(FeatureInput{fr, *normals, kps});
        best[threads] = std::min(best[threads], now() - a);
      }
    std::printf("feature=%s surface_voxel=%s keypoints=%zu one=%.3f two=%.3f\n", feature.c_str(), voxel.c_str(),
                kps.size(), best[1], best[2]);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench-frame: %s\n", e.what());
    return 1;
  }
}
