// bench-shot: one frame's SHOT / Color-SHOT in one process, the feature alone
// (frame, normals and keypoints computed first, untimed): PCL's estimator
// (backend=pcl) against semloc's own (backend=native) with one thread, then
// semloc's own with 1 and 2 threads.
//
//   bench-shot FRAME.pcd shot|shotcolor SURFACE_VOXEL [RUNS]
//
// Keypoints: us (semloc's default radius 0.03). Prints one line of key=value:
// keypoints, described, pcl_cpu and native_cpu (CPU s, user + system, of the
// compute call, 1 thread; best of RUNS), speedup, max_abs_diff, not_identical
// (values not bit-identical), drops_differing (keypoints described by one
// backend only), one and two (wall s of the native compute with 1 and 2
// threads, best of RUNS), scaling, same_1_2 (1 and 2 threads bit-identical).
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <set>
#include <string>

#include "semloc/cloud.hpp"
#include "semloc/normals.hpp"
#include "semloc/plugins.hpp"
#include "../bench-pcl/bench_clock.hpp"

using bench::cpuSeconds;
using bench::now;

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: bench-shot FRAME.pcd shot|shotcolor SURFACE_VOXEL [RUNS]\n");
    return 2;
  }
  try {
    using namespace semloc;
    const std::string path = argv[1], feature = argv[2], voxel = argv[3];
    const int runs = argc > 4 ? std::max(1, std::atoi(argv[4])) : 3;
    const auto frame = loadFrame(path);
    const auto normals = computeNormals(frame, resolveParams(normalParamSpecs(), {}, "normals"));
    const auto& di = DetectorRegistry::instance().get("us");
    const auto kps = di.make(resolveParams(di.params, {}, "us"))->detect(frame);
    const auto& fi = FeatureRegistry::instance().get(feature);
    auto make = [&](const std::string& backend) {
      return fi.make(resolveParams(fi.params, {"backend=" + backend, "surface_voxel=" + voxel}, feature));
    };
    const FeatureInput in{frame, *normals, kps};
    FeatureOutput pcl, native, two;
    double cpu[2] = {1e30, 1e30}, wall[3] = {1e30, 1e30, 1e30};
    {
      tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
      auto fp = make("pcl"), fn = make("native");
      for (int r = 0; r < runs; ++r) {
        double a = cpuSeconds();
        pcl = fp->compute(in);
        cpu[0] = std::min(cpu[0], cpuSeconds() - a);
        a = cpuSeconds();
        native = fn->compute(in);
        cpu[1] = std::min(cpu[1], cpuSeconds() - a);
      }
    }
    auto fn = make("native");
    for (int r = 0; r < runs; ++r)
      for (int t : {1, 2}) {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(t));
        const double a = now();
        auto o = fn->compute(in);
        wall[t] = std::min(wall[t], now() - a);
        if (t == 2) two = std::move(o);
      }
    // compare row by row, by keypoint
    const std::size_t dim = static_cast<std::size_t>(fn->dim());
    double worst = 0;
    std::size_t differing = 0, drops = 0, i = 0, j = 0;
    while (i < pcl.keypoint.size() || j < native.keypoint.size()) {
      if (j == native.keypoint.size() || (i < pcl.keypoint.size() && pcl.keypoint[i] < native.keypoint[j])) {
        ++drops, ++i;
      } else if (i == pcl.keypoint.size() || native.keypoint[j] < pcl.keypoint[i]) {
        ++drops, ++j;
      } else {
        for (std::size_t d = 0; d < dim; ++d) {
          const float a = pcl.values[i * dim + d], b = native.values[j * dim + d];
          worst = std::max(worst, std::fabs(double(a) - double(b)));
          differing += a != b;
        }
        ++i, ++j;
      }
    }
    const bool same12 = two.keypoint == native.keypoint && two.values == native.values;
    std::printf("feature=%s surface_voxel=%s keypoints=%zu described=%zu pcl_cpu=%.3f native_cpu=%.3f speedup=%.2f "
                "max_abs_diff=%.3g not_identical=%zu drops_differing=%zu one=%.3f two=%.3f scaling=%.2f same_1_2=%s\n",
                feature.c_str(), voxel.c_str(), kps.size(), native.keypoint.size(), cpu[0], cpu[1], cpu[0] / cpu[1],
                worst, differing, drops, wall[1], wall[2], wall[1] / wall[2], same12 ? "yes" : "NO");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench-shot: %s\n", e.what());
    return 1;
  }
}
