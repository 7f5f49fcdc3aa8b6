// The detector plug-ins (us, harris3d, narf) on every real Kinect frame (at
// half resolution: the sweep), and against PCL on office1 at full resolution.
#include <gtest/gtest.h>
#include <pcl/common/point_tests.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "semloc/cloud.hpp"
#include <pcl/keypoints/harris_3d.h>

#include "semloc/error.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/normals.hpp"
#include "semloc/parallel.hpp"
#include "semloc/plugins.hpp"
#include "half_frames.hpp"
#include "test_support.hpp"

namespace {

using namespace semloc;

const char* kDetectors[] = {"us", "harris3d", "narf"};

std::unique_ptr<Detector> makeDetector(const std::string& name, const std::vector<std::string>& overrides = {}) {
  const auto& info = DetectorRegistry::instance().get(name);
  auto d = info.make(resolveParams(info.params, overrides, "detector " + name));
  d->prepare();
  return d;
}

const FrameCloud& frame(const std::string& path) {
  static std::map<std::string, FrameCloud> cache;
  auto it = cache.find(path);
  if (it == cache.end()) it = cache.emplace(path, loadFrame(path)).first;
  return it->second;
}

std::string base(const std::string& path) { return path.substr(path.find_last_of('/') + 1); }

// Structural checks every detector output must pass.
void checkKeypoints(const FrameCloud& f, const KeypointList& k) {
  ASSERT_EQ(k.xyz.size(), 3 * k.size());
  ASSERT_EQ(k.response.size(), k.size());
  std::set<std::int64_t> seen;
  for (std::size_t i = 0; i < k.size(); ++i) {
    const auto idx = k.index[i];
    ASSERT_GE(idx, 0) << "keypoint " << i << " is not a cloud point";
    ASSERT_LT(static_cast<std::size_t>(idx), f.cloud->size());
    ASSERT_TRUE(seen.insert(idx).second) << "cloud point " << idx << " twice";
    const auto& p = (*f.cloud)[static_cast<std::size_t>(idx)];
    ASSERT_TRUE(pcl::isFinite(p));
    ASSERT_EQ(k.xyz[3 * i], p.x);
    ASSERT_EQ(k.xyz[3 * i + 1], p.y);
    ASSERT_EQ(k.xyz[3 * i + 2], p.z);
    ASSERT_TRUE(std::isfinite(k.response[i]));
  }
}

bool same(const KeypointList& a, const KeypointList& b) {
  return a.index == b.index && a.response.size() == b.response.size() &&
         std::memcmp(a.response.data(), b.response.data(), a.response.size() * sizeof(float)) == 0 &&
         a.xyz.size() == b.xyz.size() && std::memcmp(a.xyz.data(), b.xyz.data(), a.xyz.size() * sizeof(float)) == 0;
}

TEST(Detectors, Registered) {
  for (const char* d : kDetectors) EXPECT_TRUE(DetectorRegistry::instance().has(d)) << d;
  // harris3d computes its own normals: it declares their parameters
  const auto& h = DetectorRegistry::instance().get("harris3d");
  bool has_normal = false;
  for (const auto& s : h.params) has_normal |= s.name == "normal_method";
  EXPECT_TRUE(has_normal);
}

// Half resolution (tests/support/half_frames.hpp): at 640x480 the 21
// detections took over two minutes on 2 cores (narf alone seconds a frame),
// for the same checks.
TEST(Detectors, EveryDetectorOnEveryRealFrame) {
  const auto frames = test::kinectFrames();
  ASSERT_FALSE(frames.empty()) << "no Kinect frames in " << test::kinectDir();
  std::map<std::string, FrameCloud> half;
  for (const auto& path : frames) half.emplace(path, test::halfResolution(frame(path)));
  for (const char* name : kDetectors) {
    auto det = makeDetector(name);
    for (const auto& path : frames) {
      SCOPED_TRACE(std::string(name) + " " + path);
      const auto& f = half.at(path);
      const auto k = det->detect(f);
      checkKeypoints(f, k);
      std::cout << "[ count    ] " << name << " " << base(path) << " " << k.size() << " keypoints\n";
      EXPECT_GT(k.size(), 0u);
    }
  }
}

TEST(Detectors, UniformSamplingKeepsTheNearestPointOfEveryOccupiedVoxel) {
  const auto frames = test::kinectFrames();
  ASSERT_FALSE(frames.empty());
  const auto& f = frame(frames.front());
  const double r = 0.05;
  const auto k = makeDetector("us", {"radius=0.05"})->detect(f);
  // independent voxelization: key -> best (distance to centre, index)
  std::map<std::tuple<long, long, long>, std::pair<float, std::int64_t>> best;
  for (std::size_t i = 0; i < f.cloud->size(); ++i) {
    const auto& p = (*f.cloud)[i];
    if (!pcl::isFinite(p)) continue;
    const auto fx = std::floor(p.x / static_cast<float>(r)), fy = std::floor(p.y / static_cast<float>(r)),
               fz = std::floor(p.z / static_cast<float>(r));
    const Eigen::Vector3f c((fx + 0.5f) * static_cast<float>(r), (fy + 0.5f) * static_cast<float>(r),
                            (fz + 0.5f) * static_cast<float>(r));
    const float d = (p.getVector3fMap() - c).squaredNorm();
    const auto key = std::make_tuple(static_cast<long>(fx), static_cast<long>(fy), static_cast<long>(fz));
    auto it = best.find(key);
    if (it == best.end() || d < it->second.first) best[key] = {d, static_cast<std::int64_t>(i)};
  }
  EXPECT_EQ(k.size(), best.size());
  std::set<std::int64_t> expect, got(k.index.begin(), k.index.end());
  for (const auto& [_, v] : best) expect.insert(v.second);
  // float rounding of the voxel centre may pick a different nearest point in a few voxels
  std::size_t common = 0;
  for (auto i : got) common += expect.count(i);
  EXPECT_GT(common, expect.size() * 99 / 100) << common << " of " << expect.size();
}

TEST(Detectors, Harris3dRespectsThresholdAndGivesHundredsToThousands) {
  const auto& f = frame(test::kinectDir() + "/office1.pcd");
  const auto k = makeDetector("harris3d")->detect(f);
  checkKeypoints(f, k);
  EXPECT_GE(k.size(), 100u);
  EXPECT_LE(k.size(), 5000u);
  for (float r : k.response) EXPECT_GE(r, 0.01f);
  // a higher threshold keeps a subset
  const auto k2 = makeDetector("harris3d", {"threshold=0.02"})->detect(f);
  EXPECT_LT(k2.size(), k.size());
  std::set<std::int64_t> all(k.index.begin(), k.index.end());
  for (auto i : k2.index) EXPECT_TRUE(all.count(i)) << i;
  // non-maximum suppression: no two keypoints closer than... the suppression
  // keeps local maxima within radius, so keypoints with equal responses aside,
  // neighbours within radius cannot both be maxima unless equal
  float r = 0;
  for (const auto& spec : DetectorRegistry::instance().get("harris3d").params)
    if (spec.name == "radius") r = spec.default_value.get<float>();
  ASSERT_GT(r, 0.f);
  std::size_t close_pairs = 0;
  for (std::size_t a = 0; a < k.size(); ++a)
    for (std::size_t b = a + 1; b < k.size(); ++b) {
      const Eigen::Vector3f pa(k.xyz[3 * a], k.xyz[3 * a + 1], k.xyz[3 * a + 2]);
      const Eigen::Vector3f pb(k.xyz[3 * b], k.xyz[3 * b + 1], k.xyz[3 * b + 2]);
      if ((pa - pb).norm() < r && k.response[a] != k.response[b]) ++close_pairs;
    }
  EXPECT_EQ(close_pairs, 0u);
}

TEST(Detectors, NarfKeypointsAreInterestingEnough) {
  const auto& f = frame(test::kinectDir() + "/office1.pcd");
  const auto k = makeDetector("narf")->detect(f);
  checkKeypoints(f, k);
  ASSERT_GT(k.size(), 0u);
  for (float r : k.response) EXPECT_GE(r, 0.45f);
  const auto k2 = makeDetector("narf", {"min_interest_value=0.7"})->detect(f);
  EXPECT_LT(k2.size(), k.size());
}

TEST(Detectors, Deterministic) {
  const auto frames = test::kinectFrames();
  ASSERT_FALSE(frames.empty());
  // one frame per detector, a different one each
  std::size_t i = 0;
  for (const char* name : kDetectors) {
    const auto& f = frame(frames[(i++ * 3) % frames.size()]);
    SCOPED_TRACE(name);
    EXPECT_TRUE(same(makeDetector(name)->detect(f), makeDetector(name)->detect(f)));
  }
}

TEST(Detectors, Harris3dIsPclsHarrisKeypoint3DBitForBit) {
  // semloc's parallel harris3d against pcl::HarrisKeypoint3D (HARRIS, no
  // refinement, non-maximum suppression) on the same thinned surface
  for (const char* name : {"office1.pcd", "table_scene_mug_stereo_textured.pcd", "five_people.pcd"}) {
    SCOPED_TRACE(name);
    const auto& f = frame(test::kinectDir() + "/" + name);
    const auto& info = DetectorRegistry::instance().get("harris3d");
    const Params p = resolveParams(info.params, {}, "harris3d");
    const auto normals = computeNormals(f, p);
    const Surface s = makeSurface(f, *normals, p.num("surface_voxel"));
    using Harris = pcl::HarrisKeypoint3D<PointT, pcl::PointXYZI, pcl::Normal>;
    Harris h(Harris::HARRIS, static_cast<float>(p.num("radius")), static_cast<float>(p.num("threshold")));
    h.setNumberOfThreads(1);
    h.setInputCloud(s.cloud);
    h.setNormals(s.normals);
    h.setNonMaxSupression(true);
    h.setRefine(false);
    h.setSearchMethod(s.tree);
    pcl::PointCloud<pcl::PointXYZI> kps;
    h.compute(kps);
    const auto kidx = h.getKeypointsIndices();
    std::vector<std::pair<std::int64_t, float>> want;  // (cloud index, response) in surface order
    for (std::size_t k = 0; k < kps.size(); ++k)
      want.emplace_back(s.index[static_cast<std::size_t>(kidx->indices[k])], kps[k].intensity);
    std::sort(want.begin(), want.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    const KeypointList got = makeDetector("harris3d")->detect(f);
    ASSERT_EQ(got.size(), want.size());
    EXPECT_GT(got.size(), 10u);
    for (std::size_t k = 0; k < want.size(); ++k) {
      ASSERT_EQ(got.index[k], want[k].first) << k;
      ASSERT_EQ(std::memcmp(&got.response[k], &want[k].second, sizeof(float)), 0) << k;
    }
  }
}

TEST(Detectors, Harris3dAloneAndInsideABatchTaskGiveTheSameKeypoints) {
  // on its own (localize) harris3d's loops take every core; in a batch
  // stage's frame task they nest in the same pool: the same keypoints in the same order
  const auto& f = frame(test::kinectDir() + "/office1.pcd");
  const auto d = makeDetector("harris3d");
  const KeypointList alone = d->detect(f);
  KeypointList in_task;
  parallelFor(2, [&](std::size_t i) {
    if (i == 0) in_task = d->detect(f);
  });
  ASSERT_GT(alone.size(), 100u);
  EXPECT_EQ(alone.index, in_task.index);
  EXPECT_EQ(alone.xyz, in_task.xyz);
  EXPECT_EQ(alone.response, in_task.response);
  EXPECT_TRUE(std::is_sorted(alone.index.begin(), alone.index.end()));
}

TEST(Detectors, Harris3dGivesTheSameKeypointsWithOneAndTwoThreads) {
  // the response and the non-maximum suppression search RadiusGrid in parallel blocks
  const auto& f = frame(test::kinectDir() + "/office1.pcd");
  const auto d = makeDetector("harris3d");
  KeypointList one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = d->detect(f);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = d->detect(f);
  }
  ASSERT_GT(one.size(), 100u);
  EXPECT_EQ(one.index, two.index);
  EXPECT_EQ(one.xyz, two.xyz);
  EXPECT_EQ(one.response, two.response);
}

TEST(Detectors, AllNaNAndTinyCloudsGiveNoKeypoints) {
  FrameCloud f;
  f.path = "all-nan";
  auto c = std::make_shared<Cloud>(640, 480);
  for (auto& p : *c) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  c->is_dense = false;
  f.cloud = c;
  for (const char* name : kDetectors) {
    SCOPED_TRACE(name);
    KeypointList k;
    ASSERT_NO_THROW(k = makeDetector(name)->detect(f));
    EXPECT_EQ(k.size(), 0u);
  }
  // one valid point in the middle of NaNs
  c->at(320, 240).x = 0.f;
  c->at(320, 240).y = 0.f;
  c->at(320, 240).z = 1.f;
  for (const char* name : kDetectors) {
    SCOPED_TRACE(name);
    KeypointList k;
    ASSERT_NO_THROW(k = makeDetector(name)->detect(f));
    checkKeypoints(f, k);
  }
}

TEST(Detectors, BadParametersThrow) {
  for (const char* name : kDetectors) {
    const std::string key = std::string(name) == "narf" ? "support_size" : "radius";
    const auto& info = DetectorRegistry::instance().get(name);
    EXPECT_THROW(info.make(resolveParams(info.params, {key + "=0"}, name)), Error) << name;
  }
}

}  // namespace
