// bench-normals: radius normals of one frame, semloc's own against PCL's, in
// one process (tools/benchmark part 3).
//
//   bench-normals RADIUS RUNS FRAME.pcd...
//
// Per frame, best of RUNS each (alternating, so a load change hits both):
//   pcl_plain   CPU s of what a PCL user writes: removeNaNFromPointCloud, then
//               pcl::NormalEstimation with a sorted kd-tree on the NaN-free cloud
//   pcl_semloc  CPU s of semloc's normal_backend=pcl (NormalEstimationOMP, one
//               thread, on the organized cloud with the finite points' indices)
//   native_cpu  CPU s of semloc's normal_backend=native with 1 thread
//   one, two    wall s of normal_backend=native with 1 and 2 threads
//   max_abs_diff  largest |difference| of normal or curvature, native against
//               pcl_plain's normals; nan_mismatch: points NaN on one side only;
//               not_bit_identical: finite normals whose bytes differ
//   same_1_2    native's normals byte-identical at 1 and 2 threads
// One line of key=value per frame.
#include <pcl/common/point_tests.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/filter.h>
#include <pcl/search/kdtree.h>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "semloc/cloud.hpp"
#include "semloc/normals.hpp"
#include "bench_clock.hpp"

using bench::cpuSeconds;
using bench::now;

namespace {
bool finite(const pcl::Normal& n) {
  return std::isfinite(n.normal_x) && std::isfinite(n.normal_y) && std::isfinite(n.normal_z);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: bench-normals RADIUS RUNS FRAME.pcd...\n");
    return 2;
  }
  try {
    using namespace semloc;
    const double r = std::stod(argv[1]);
    const int runs = std::max(1, std::atoi(argv[2]));
    const Params pcl_params = resolveParams(normalParamSpecs(),
                                            {"normal_method=radius", "normal_radius=" + std::string(argv[1]),
                                             "normal_backend=pcl"},
                                            "normals");
    for (int a = 3; a < argc; ++a) {
      FrameCloud f = loadFrame(argv[a]);
      f.normals_memo.reset();  // every run computes
      double best_plain = 1e30, best_semloc_pcl = 1e30, best_native_cpu = 1e30, best1 = 1e30, best2 = 1e30;
      Normals plain_full, native1, native2;
      for (int run = 0; run < runs; ++run) {
        {  // the plain PCL program's normals
          const double c0 = cpuSeconds();
          pcl::PointCloud<PointT> dense;
          pcl::Indices kept;
          pcl::removeNaNFromPointCloud(*f.cloud, dense, kept);
          pcl::NormalEstimation<PointT, pcl::Normal> ne;
          ne.setInputCloud(std::make_shared<pcl::PointCloud<PointT>>(dense));
          ne.setSearchMethod(std::make_shared<pcl::search::KdTree<PointT>>());
          ne.setRadiusSearch(r);
          ne.setViewPoint(0.f, 0.f, 0.f);
          Normals out;
          ne.compute(out);
          best_plain = std::min(best_plain, cpuSeconds() - c0);
          if (run == 0) {  // back to the organized layout, for the comparison
            pcl::Normal undefined;
            undefined.normal_x = undefined.normal_y = undefined.normal_z = undefined.curvature = NAN;
            plain_full.points.assign(f.cloud->size(), undefined);
            for (std::size_t k = 0; k < kept.size(); ++k) plain_full[static_cast<std::size_t>(kept[k])] = out[k];
          }
        }
        {
          tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
          const double c0 = cpuSeconds();
          const auto n = computeNormals(f, pcl_params);
          best_semloc_pcl = std::min(best_semloc_pcl, cpuSeconds() - c0);
        }
        for (int threads : {1, 2}) {
          tbb::global_control g(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
          Normals& dst = threads == 1 ? native1 : native2;
          const double c0 = cpuSeconds(), w0 = now();
          nativeRadiusNormals(*f.cloud, r, dst);
          const double w = now() - w0, c = cpuSeconds() - c0;
          if (threads == 1) {
            best1 = std::min(best1, w);
            best_native_cpu = std::min(best_native_cpu, c);
          } else {
            best2 = std::min(best2, w);
          }
        }
      }
      double max_diff = 0;
      std::size_t nan_mismatch = 0, not_bit = 0, finite_count = 0;
      for (std::size_t i = 0; i < native1.size(); ++i) {
        const auto& x = native1[i];
        const auto& y = plain_full[i];
        if (finite(x) != finite(y)) {
          ++nan_mismatch;
          continue;
        }
        if (!finite(x)) continue;
        ++finite_count;
        for (int k = 0; k < 3; ++k) max_diff = std::max(max_diff, double(std::abs(x.normal[k] - y.normal[k])));
        max_diff = std::max(max_diff, double(std::abs(x.curvature - y.curvature)));
        not_bit += std::memcmp(x.normal, y.normal, 3 * sizeof(float)) != 0 ||
                   std::memcmp(&x.curvature, &y.curvature, sizeof(float)) != 0;
      }
      const bool same12 = native1.size() == native2.size() &&
                          std::memcmp(native1.points.data(), native2.points.data(), native1.size() * sizeof(pcl::Normal)) == 0;
      std::printf(
          "frame=%s points=%zu normals=%zu pcl_plain=%.3f pcl_semloc=%.3f native_cpu=%.3f one=%.3f two=%.3f "
          "max_abs_diff=%.3g nan_mismatch=%zu not_bit_identical=%zu same_1_2=%s\n",
          argv[a], static_cast<std::size_t>(countFinite(*f.cloud)), finite_count, best_plain, best_semloc_pcl,
          best_native_cpu, best1, best2, max_diff, nan_mismatch, not_bit, same12 ? "yes" : "no");
      std::fflush(stdout);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench-normals: %s\n", e.what());
    return 1;
  }
}
