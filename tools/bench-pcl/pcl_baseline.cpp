// pcl-baseline: the PCL program a user would write for one of semloc's local
// features, plain and single-threaded, with semloc's default parameters: load
// the PCD, integral-image normals (covariance, smoothing 10 px, max depth
// change 0.02 m), uniform-sampling keypoints (0.03 m), the valid points (finite
// position and normal) as search surface, a sorted kd-tree, and
// pcl::FPFHEstimation / PFHEstimation / PFHRGBEstimation at radius 0.05 m;
// or pcl::SHOTEstimation / SHOTColorEstimation (shot, shotcolor) at radius
// 0.08 m with their own local reference frame (SHOTLocalReferenceFrameEstimation,
// same radius), the classes' defaults.
// It links PCL only: nothing of semloc.
//
//   pcl-baseline [--normals integral|radius=R] FEATURE US_RADIUS OUT.bin FRAME.pcd...
//
// --normals radius=R: instead of the integral image, the PCL user's usual
// normals: pcl::removeNaNFromPointCloud, then pcl::NormalEstimation with a
// sorted kd-tree of radius R (viewpoint 0, 0, 0) on the NaN-free cloud (the
// "normals" time covers both); the search surface is then the NaN-free points
// with a finite normal. Default: integral.
// (US_RADIUS: semloc's default is 0.03; the benchmark thins the keypoints of
// pfh and pfhrgb, whose PCL-exact cost is ~10 min per 640x480 frame at 0.03.)
// OUT.bin: for each frame: the keypoint count (uint64) and dim (int32), then
// for each keypoint: x y z (float32), the number of surface points within the
// radius (int32), the descriptor (float32 x dim).
// stdout: one line per frame, "frame load normals keypoints feature total"
// in CPU seconds of this process (user + system), then a line "keypoints N".
#include <pcl/common/point_tests.h>
#include <pcl/features/fpfh.h>
#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/filter.h>
#include <pcl/features/pfh.h>
#include <pcl/features/pfhrgb.h>
#include <pcl/features/shot.h>
#include <pcl/filters/uniform_sampling.h>
#include <pcl/io/pcd_io.h>
#include <pcl/search/kdtree.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <fstream>
#include <iostream>
#include <string>
#include "bench_clock.hpp"

using bench::cpuSeconds;

using PointT = pcl::PointXYZRGBA;

namespace {

// radius: 0.05 m for fpfh / pfh / pfhrgb; 0.08 m for SHOT and Color-SHOT
// (semloc's default), which build their own local reference frame.
template <class Estimator, class Signature>
void describe(Estimator& est, const pcl::PointCloud<PointT>::Ptr& keypoints,
              const pcl::PointCloud<PointT>::Ptr& surface, const pcl::PointCloud<pcl::Normal>::Ptr& normals,
              const pcl::search::KdTree<PointT>::Ptr& tree, double radius, pcl::PointCloud<Signature>& out) {
  est.setInputCloud(keypoints);
  est.setSearchSurface(surface);
  est.setInputNormals(normals);
  est.setSearchMethod(tree);
  est.setRadiusSearch(radius);
  est.compute(out);
}

// The descriptor is the signature's `histogram` array (the PFH family) or its
// `descriptor` array (SHOT).
template <class Signature>
void write(std::ofstream& f, const pcl::PointCloud<PointT>& kp, const std::vector<std::int32_t>& count,
           const pcl::PointCloud<Signature>& d) {
  const std::uint64_t n = kp.size();
  const std::int32_t dim = Signature::descriptorSize();
  f.write(reinterpret_cast<const char*>(&n), sizeof n);
  f.write(reinterpret_cast<const char*>(&dim), sizeof dim);
  for (std::size_t i = 0; i < kp.size(); ++i) {
    const float xyz[3] = {kp[i].x, kp[i].y, kp[i].z};
    f.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
    f.write(reinterpret_cast<const char*>(&count[i]), sizeof(std::int32_t));
    if constexpr (requires { d[i].histogram; })
      f.write(reinterpret_cast<const char*>(d[i].histogram), sizeof d[i].histogram);
    else
      f.write(reinterpret_cast<const char*>(d[i].descriptor), sizeof d[i].descriptor);
  }
}

// --normals radius=R: NormalEstimation, sorted kd-tree, on the NaN-free cloud.
// Returns that cloud; `normals` holds one normal per point of it.
pcl::PointCloud<PointT>::Ptr radiusNormals(const pcl::PointCloud<PointT>& cloud, double r,
                                           pcl::PointCloud<pcl::Normal>& normals) {
  auto dense = std::make_shared<pcl::PointCloud<PointT>>();
  pcl::Indices kept;
  pcl::removeNaNFromPointCloud(cloud, *dense, kept);
  pcl::NormalEstimation<PointT, pcl::Normal> ne;
  ne.setInputCloud(dense);
  ne.setSearchMethod(std::make_shared<pcl::search::KdTree<PointT>>());
  ne.setRadiusSearch(r);
  ne.setViewPoint(0.f, 0.f, 0.f);
  ne.compute(normals);
  return dense;
}

}  // namespace

int main(int argc, char** argv) {
  double normal_radius = 0;  // 0: integral-image normals
  if (argc > 2 && std::string(argv[1]) == "--normals") {
    const std::string v = argv[2];
    if (v.rfind("radius=", 0) == 0) {
      try {
        normal_radius = std::stod(v.substr(7));
      } catch (const std::exception&) {
        normal_radius = -1;
      }
      if (!(normal_radius > 0)) {
        std::cerr << "pcl-baseline: --normals radius=R needs a radius > 0, not '" << v << "'\n";
        return 2;
      }
    } else if (v != "integral") {
      std::cerr << "pcl-baseline: --normals must be integral or radius=R, not '" << v << "'\n";
      return 2;
    }
    argv += 2;
    argc -= 2;
  }
  if (argc < 5) {
    std::cerr << "usage: pcl-baseline [--normals integral|radius=R] fpfh|pfh|pfhrgb|shot|shotcolor US_RADIUS OUT.bin FRAME.pcd...\n";
    return 2;
  }
  const std::string feature = argv[1];
  const bool shot = feature == "shot" || feature == "shotcolor";
  if (feature != "fpfh" && feature != "pfh" && feature != "pfhrgb" && !shot) {
    std::cerr << "pcl-baseline: unknown feature '" << feature << "'\n";
    return 2;
  }
  const double us_radius = std::stod(argv[2]);
  std::ofstream out(argv[3], std::ios::binary);
  if (!out) {
    std::cerr << "pcl-baseline: cannot write " << argv[3] << "\n";
    return 1;
  }
  std::size_t total_kp = 0;
  for (int a = 4; a < argc; ++a) {
    const double t0 = cpuSeconds();
    auto cloud = std::make_shared<pcl::PointCloud<PointT>>();
    if (pcl::io::loadPCDFile(argv[a], *cloud) != 0) {
      std::cerr << "pcl-baseline: cannot read " << argv[a] << "\n";
      return 1;
    }
    const double t1 = cpuSeconds();
    auto normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
    pcl::PointCloud<PointT>::Ptr points = cloud;  // the points the normals belong to
    if (normal_radius > 0) {
      points = radiusNormals(*cloud, normal_radius, *normals);
    } else {
      pcl::IntegralImageNormalEstimation<PointT, pcl::Normal> ne;
      ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
      ne.setNormalSmoothingSize(10.0f);
      ne.setMaxDepthChangeFactor(0.02f);
      ne.setInputCloud(cloud);
      ne.compute(*normals);
    }
    const double t2 = cpuSeconds();
    auto keypoints = std::make_shared<pcl::PointCloud<PointT>>();
    pcl::UniformSampling<PointT> us;
    us.setInputCloud(cloud);
    us.setRadiusSearch(us_radius);
    us.filter(*keypoints);
    const double t3 = cpuSeconds();
    // the search surface: points with a finite position and normal
    auto surface = std::make_shared<pcl::PointCloud<PointT>>();
    auto surface_normals = std::make_shared<pcl::PointCloud<pcl::Normal>>();
    for (std::size_t i = 0; i < points->size(); ++i) {
      const auto& n = (*normals)[i];
      if (pcl::isFinite((*points)[i]) && std::isfinite(n.normal_x) && std::isfinite(n.normal_y) &&
          std::isfinite(n.normal_z)) {
        surface->push_back((*points)[i]);
        surface_normals->push_back(n);
      }
    }
    auto tree = std::make_shared<pcl::search::KdTree<PointT>>();
    tree->setInputCloud(surface);
    std::vector<std::int32_t> count(keypoints->size());
    {
      pcl::Indices nn;
      std::vector<float> d2;
      for (std::size_t i = 0; i < keypoints->size(); ++i)
        count[i] = tree->radiusSearch((*keypoints)[i], shot ? 0.08 : 0.05, nn, d2);
    }
    if (feature == "fpfh") {
      pcl::FPFHEstimation<PointT, pcl::Normal, pcl::FPFHSignature33> est;
      pcl::PointCloud<pcl::FPFHSignature33> d;
      describe(est, keypoints, surface, surface_normals, tree, 0.05, d);
      write(out, *keypoints, count, d);
    } else if (feature == "pfh") {
      pcl::PFHEstimation<PointT, pcl::Normal, pcl::PFHSignature125> est;
      pcl::PointCloud<pcl::PFHSignature125> d;
      describe(est, keypoints, surface, surface_normals, tree, 0.05, d);
      write(out, *keypoints, count, d);
    } else if (feature == "shot") {
      pcl::SHOTEstimation<PointT, pcl::Normal, pcl::SHOT352> est;
      pcl::PointCloud<pcl::SHOT352> d;
      describe(est, keypoints, surface, surface_normals, tree, 0.08, d);
      write(out, *keypoints, count, d);
    } else if (feature == "shotcolor") {
      pcl::SHOTColorEstimation<PointT, pcl::Normal, pcl::SHOT1344> est;
      pcl::PointCloud<pcl::SHOT1344> d;
      describe(est, keypoints, surface, surface_normals, tree, 0.08, d);
      write(out, *keypoints, count, d);
    } else {
      pcl::PFHRGBEstimation<PointT, pcl::Normal, pcl::PFHRGBSignature250> est;
      pcl::PointCloud<pcl::PFHRGBSignature250> d;
      describe(est, keypoints, surface, surface_normals, tree, 0.05, d);
      write(out, *keypoints, count, d);
    }
    const double t4 = cpuSeconds();
    total_kp += keypoints->size();
    std::printf("%s %.3f %.3f %.3f %.3f %.3f\n", argv[a], t1 - t0, t2 - t1, t3 - t2, t4 - t3, t4 - t0);
  }
  std::printf("keypoints %zu\n", total_kp);
  out.close();
  if (!out) {
    std::cerr << "pcl-baseline: write failed: " << argv[3] << "\n";
    return 1;
  }
  return 0;
}
