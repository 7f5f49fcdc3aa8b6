// semloc's own SHOT / Color-SHOT (semloc/shot.hpp) against PCL 1.13 on a real
// Kinect frame (organized, with NaN points): the local reference frame alone
// (pcl::SHOTLocalReferenceFrameEstimation), then whole descriptors against
// backend=pcl (pcl::SHOTEstimationOMP / SHOTColorEstimationOMP) in PCL-exact
// and bounded mode, keypoints whose frame fails, and 1 vs 2 threads.
#include <gtest/gtest.h>
#include <pcl/features/shot_lrf.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <random>

#include "semloc/cloud.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/normals.hpp"
#include "semloc/pair_features.hpp"
#include "semloc/plugins.hpp"
#include "semloc/shot.hpp"
#include "test_support.hpp"

namespace {

using namespace semloc;
using semloc::test::kinectDir;

struct Data {
  FrameCloud frame;
  std::shared_ptr<const Normals> normals;
  KeypointList us;  // us keypoints (radius 0.03)
};

const Data& data() {
  static const Data d = [] {
    Data x;
    x.frame = loadFrame(kinectDir() + "/office1.pcd");
    x.normals = computeNormals(x.frame, resolveParams(normalParamSpecs(), {}, "normals"));
    const auto& info = DetectorRegistry::instance().get("us");
    x.us = info.make(resolveParams(info.params, {}, "us"))->detect(x.frame);
    return x;
  }();
  return d;
}

KeypointList everyNth(const KeypointList& k, std::size_t step, float dz = 0.f) {
  KeypointList o;
  for (std::size_t i = 0; i < k.size(); i += step) {
    o.xyz.insert(o.xyz.end(), {k.xyz[3 * i], k.xyz[3 * i + 1], k.xyz[3 * i + 2] + dz});
    o.index.push_back(k.index[i]);
    o.response.push_back(k.response[i]);
  }
  return o;
}

// ---------------------------------------------------------------- atan2, acos

TEST(Shot, Atan2AndAcosWithin1e14OfLibm) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_atan = 0, worst_acos = 0;
  auto atan2At = [&](double y, double x) {
    worst_atan = std::max(worst_atan, std::fabs(shotAtan2(y, x) - std::atan2(y, x)));
  };
  for (int i = 0; i < 200000; ++i) {
    const double s = std::exp2(40 * u(rng));  // scales from 1e-12 to 1e12
    atan2At(s * u(rng), s * u(rng));
    const double c = u(rng);
    worst_acos = std::max(worst_acos, std::fabs(shotAcos(c) - std::acos(c)));
  }
  // axes, diagonals, the reduction's edge tan(pi / 8), +0 with x < 0
  for (double y : {0.0, 1.0, -1.0, 0.41421356237309503, -0.41421356237309503, 1e-300})
    for (double x : {1.0, -1.0, 0.0, 2.0, -3.0})
      if (x != 0 || y != 0) atan2At(y, x);
  for (double c : {-1.0, -0.7071067811865476, -1e-17, 0.0, 1e-17, 0.5, 0.7071067811865476, 1.0})
    worst_acos = std::max(worst_acos, std::fabs(shotAcos(c) - std::acos(c)));
  EXPECT_EQ(shotAtan2(0.0, -1.0), std::atan2(0.0, -1.0));
  EXPECT_EQ(shotAcos(0.0), std::acos(0.0));
  EXPECT_LE(worst_atan, 1e-14);
  EXPECT_LE(worst_acos, 1e-14);
  std::cout << "[ trig ] max |atan2 - libm| " << worst_atan << ", max |acos - libm| " << worst_acos << "\n";
}

// ---------------------------------------------------------------- the local reference frame

void expectSameFrames(double voxel, double radius, float dz) {
  const auto& d = data();
  const Surface s = makeSurface(d.frame, *d.normals, voxel);
  const PointSoA soa = surfaceSoA(d.frame, *d.normals, voxel);
  ASSERT_EQ(soa.size(), s.cloud->size());
  const KeypointList kps = everyNth(d.us, 97, dz);
  auto kp = keypointCloud(d.frame, kps, s);
  pcl::SHOTLocalReferenceFrameEstimation<PointT, pcl::ReferenceFrame> lrf;
  lrf.setInputCloud(kp);
  lrf.setSearchSurface(s.cloud);
  lrf.setRadiusSearch(radius);
  pcl::PointCloud<pcl::ReferenceFrame> frames;
  lrf.compute(frames);
  ASSERT_EQ(frames.size(), kp->size());
  const RadiusGrid grid(soa.x.data(), soa.y.data(), soa.z.data(), soa.size(), radius);
  std::vector<std::int32_t> idx;
  std::vector<float> d2;
  double worst = 0;
  std::size_t failed = 0, bitwise = 0;
  for (std::size_t k = 0; k < kp->size(); ++k) {
    const float q[3] = {(*kp)[k].x, (*kp)[k].y, (*kp)[k].z};
    idx.clear();
    d2.clear();
    grid.search(q[0], q[1], q[2], idx, d2);
    RadiusGrid::sortFlann(idx, d2);
    float rf[9];
    const bool ok = shotReferenceFrame(soa, q, idx.data(), d2.data(), idx.size(), radius, rf);
    const float* p = frames[k].rf;
    ASSERT_EQ(ok, std::isfinite(p[0])) << "keypoint " << k << " with " << idx.size() << " neighbours";
    if (!ok) {
      ++failed;
      for (int i = 0; i < 9; ++i) EXPECT_TRUE(std::isnan(rf[i]));
      continue;
    }
    bitwise += std::memcmp(rf, p, sizeof rf) == 0;
    for (int i = 0; i < 9; ++i) worst = std::max(worst, std::fabs(double(rf[i]) - double(p[i])));
  }
  EXPECT_LE(worst, 1e-5);
  std::cout << "[ lrf ] voxel " << voxel << " dz " << dz << ": " << kp->size() << " frames, " << failed
            << " failed, " << bitwise << " bit-identical, max |diff| " << worst << "\n";
}

TEST(Shot, ReferenceFrameEqualsPcl) {
  expectSameFrames(0.01, 0.08, 0.f);
  expectSameFrames(0.0, 0.08, 0.f);
}

TEST(Shot, ReferenceFrameFailsWherePclFails) {
  // keypoints moved 7.6 cm towards the camera: a few surface points (or none)
  // inside the sphere, so some frames have fewer than 5 and fail
  expectSameFrames(0.01, 0.08, -0.076f);
}

// ---------------------------------------------------------------- descriptors

FeatureOutput run(const std::string& feature, const std::string& backend, const KeypointList& kps,
                  const std::string& voxel, const std::string& min_nn = "5") {
  const auto& d = data();
  const auto& info = FeatureRegistry::instance().get(feature);
  auto f = info.make(resolveParams(
      info.params, {"backend=" + backend, "surface_voxel=" + voxel, "min_neighbours=" + min_nn}, feature));
  return f->compute(FeatureInput{d.frame, *d.normals, kps});
}

void expectSameDescriptors(const std::string& feature, const KeypointList& kps, const std::string& voxel,
                           const std::string& min_nn = "5", bool most_described = true) {
  const auto ours = run(feature, "native", kps, voxel, min_nn);
  const auto pcl = run(feature, "pcl", kps, voxel, min_nn);
  ASSERT_EQ(ours.keypoint, pcl.keypoint) << feature << ": the same keypoints are described";
  ASSERT_EQ(ours.dropped, pcl.dropped);
  ASSERT_EQ(ours.values.size(), pcl.values.size());
  if (most_described) ASSERT_GT(ours.keypoint.size(), kps.size() / 2);
  double worst = 0;
  std::size_t differing = 0;
  for (std::size_t i = 0; i < ours.values.size(); ++i) {
    const double e = std::fabs(double(ours.values[i]) - double(pcl.values[i]));
    worst = std::max(worst, e);
    differing += ours.values[i] != pcl.values[i];
  }
  EXPECT_LE(worst, 1e-5) << feature << " surface_voxel=" << voxel;
  std::cout << "[ " << feature << " ] voxel " << voxel << ": " << ours.keypoint.size() << " descriptors, "
            << ours.dropped << " dropped, max |diff| " << worst << ", values not bit-identical " << differing
            << " of " << ours.values.size() << "\n";
}

TEST(Shot, ShotEqualsPcl) {
  expectSameDescriptors("shot", everyNth(data().us, 311), "0");
  expectSameDescriptors("shot", everyNth(data().us, 37), "0.01");
}

TEST(Shot, ShotColorEqualsPcl) {
  expectSameDescriptors("shotcolor", everyNth(data().us, 311), "0");
  expectSameDescriptors("shotcolor", everyNth(data().us, 37), "0.01");
}

TEST(Shot, HarrisKeypointsEqualPcl) {
  // another detector's points (its keypoints are cloud points too: the
  // index -1 path, colour of the nearest surface point, is not reached here)
  const auto& info = DetectorRegistry::instance().get("harris3d");
  const auto kps = info.make(resolveParams(info.params, {}, "harris3d"))->detect(data().frame);
  std::size_t off_cloud = 0;
  for (auto i : kps.index) off_cloud += i < 0;
  std::cout << "[ harris3d ] " << kps.size() << " keypoints, " << off_cloud << " not cloud points\n";
  expectSameDescriptors("shot", kps, "0.01");
  expectSameDescriptors("shotcolor", kps, "0.01");
}

TEST(Shot, KeypointsOffTheCloudTakeTheNearestSurfaceColour) {
  // index -1, moved 3 mm: the reference colour is the nearest surface point's
  KeypointList kps = everyNth(data().us, 97, 0.003f);
  for (auto& i : kps.index) i = -1;
  expectSameDescriptors("shotcolor", kps, "0.01");
  expectSameDescriptors("shotcolor", kps, "0");
}

TEST(Shot, DropsWherePclDrops) {
  // min_neighbours=1: keypoints off the surface with 1..4 neighbours reach
  // PCL, whose frame (or descriptor) is then NaN
  for (const char* f : {"shot", "shotcolor"}) {
    const auto kps = everyNth(data().us, 41, -0.076f);
    expectSameDescriptors(f, kps, "0.01", "1", /*most_described=*/false);
    const auto o = run(f, "native", kps, "0.01", "1");
    const auto o5 = run(f, "native", kps, "0.01", "5");
    EXPECT_GT(o.dropped, 0u) << f;
    EXPECT_EQ(o.keypoint, o5.keypoint) << f << ": below 5 neighbours SHOT never describes";
  }
}

TEST(Shot, SameOutputWhateverTheThreadCount) {
  const auto kps = everyNth(data().us, 13);
  for (const char* f : {"shot", "shotcolor"}) {
    const auto two = run(f, "native", kps, "0.01");
    FeatureOutput one;
    {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
      one = run(f, "native", kps, "0.01");
    }
    EXPECT_EQ(one.keypoint, two.keypoint) << f;
    EXPECT_EQ(one.values, two.values) << f;
    EXPECT_EQ(one.dropped, two.dropped) << f;
  }
}

TEST(Shot, UnknownBackendIsRefused) {
  for (const char* f : {"shot", "shotcolor"}) {
    const auto& info = FeatureRegistry::instance().get(f);
    EXPECT_THROW(info.make(resolveParams(info.params, {"backend=gpu"}, f)), Error) << f;
  }
}

}  // namespace
