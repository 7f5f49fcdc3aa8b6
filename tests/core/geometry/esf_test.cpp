// semloc::computeEsf and the "esf" feature: deterministic, NaN-safe, and
// faithful to PCL's ESFEstimation (compared on NaN-free frames).
#include <gtest/gtest.h>
#include <pcl/common/point_tests.h>

#include <pcl/features/esf.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <numeric>
#include <thread>

#include "semloc/cloud.hpp"
#include "semloc/error.hpp"
#include "semloc/esf.hpp"
#include "semloc/normals.hpp"
#include "semloc/plugins.hpp"
#include "test_support.hpp"

namespace {

using namespace semloc;

double l1(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::abs(double(a[i]) - b[i]);
  return s;
}

std::vector<float> pclEsf(const Cloud& c) {
  auto xyz = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const auto& p : c)
    if (pcl::isFinite(p)) xyz->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  xyz->is_dense = true;
  pcl::ESFEstimation<pcl::PointXYZ, pcl::ESFSignature640> est;
  est.setInputCloud(xyz);
  pcl::PointCloud<pcl::ESFSignature640> out;
  est.compute(out);
  return std::vector<float>(out[0].histogram, out[0].histogram + 640);
}

std::vector<float> esf(const Cloud& c, std::uint64_t seed = 0) {
  EsfOptions o;
  o.seed = seed;
  return computeEsf(c, o);
}

void checkHistogram(const std::vector<float>& h) {
  ASSERT_EQ(h.size(), 640u);
  double s = 0;
  for (float v : h) {
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_GE(v, 0.f);
    s += v;
  }
  EXPECT_NEAR(s, 1.0, 1e-4);
}

TEST(Esf, DeterministicNaNSafeAndSeeded) {
  const auto frames = test::kinectFrames();
  ASSERT_FALSE(frames.empty());
  const auto f = loadFrame(test::kinectDir() + "/office1.pcd");
  ASSERT_FALSE(f.cloud->is_dense);
  const auto a = esf(*f.cloud);
  checkHistogram(a);
  EXPECT_EQ(a, esf(*f.cloud)) << "same frame, same seed -> same descriptor";
  // NaN points are skipped: the NaN-free copy gives the same bytes
  Cloud clean;
  for (const auto& p : *f.cloud)
    if (pcl::isFinite(p)) clean.push_back(p);
  EXPECT_EQ(a, esf(clean));
  const auto b = esf(*f.cloud, 1);
  checkHistogram(b);
  EXPECT_NE(a, b) << "another seed draws other triples";
  // concurrent calls give the same bytes (no global state)
  std::vector<std::vector<float>> par(4);
  std::vector<std::thread> th;
  for (std::size_t i = 0; i < par.size(); ++i) th.emplace_back([&, i] { par[i] = esf(*f.cloud, i % 2); });
  for (auto& t : th) t.join();
  for (std::size_t i = 0; i < par.size(); ++i) EXPECT_EQ(par[i], i % 2 ? b : a) << i;
}

TEST(Esf, FaithfulToPclsEsfEstimation) {
  // semloc vs PCL on the same NaN-free frame: as close as two PCL runs (which
  // differ by their clock seed) or two semloc seeds, and far closer than the
  // descriptors of different scenes.
  const auto frames = test::kinectFrames();
  ASSERT_GE(frames.size(), 2u);
  std::vector<std::vector<float>> ours, theirs;
  double mean_ours_pcl = 0, mean_seeds = 0;
  for (const auto& path : frames) {
    const auto f = loadFrame(path);
    ours.push_back(esf(*f.cloud));
    theirs.push_back(pclEsf(*f.cloud));
    const double d = l1(ours.back(), theirs.back()), n = l1(ours.back(), esf(*f.cloud, 12345));
    mean_ours_pcl += d / static_cast<double>(frames.size());
    mean_seeds += n / static_cast<double>(frames.size());
    std::cout << "[ esf      ] " << path.substr(path.rfind('/') + 1) << ": L1(semloc, PCL) = " << d
              << ", L1(semloc seed 0, seed 12345) = " << n << "\n";
  }
  const auto f0 = loadFrame(frames[0]);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // PCL seeds rand() with time(nullptr)
  const double pcl_pcl = l1(theirs[0], pclEsf(*f0.cloud));
  EXPECT_GT(pcl_pcl, 0.0) << "two PCL runs in different seconds should differ";
  double worst_ours_pcl = 0, nearest_other = 1e9;
  auto scene = [&](std::size_t k) {  // the frame_2012... files are one grabber sequence
    const auto n = frames[k].substr(frames[k].rfind('/') + 1);
    return n.rfind("frame_", 0) == 0 ? std::string("frame_") : n;
  };
  for (std::size_t i = 0; i < frames.size(); ++i) {
    checkHistogram(ours[i]);
    worst_ours_pcl = std::max(worst_ours_pcl, l1(ours[i], theirs[i]));
    for (std::size_t j = 0; j < frames.size(); ++j)
      if (scene(j) != scene(i)) nearest_other = std::min(nearest_other, l1(ours[i], theirs[j]));
  }
  std::cout << "[ esf      ] mean L1(semloc, PCL) = " << mean_ours_pcl << ", mean L1(two semloc seeds) = " << mean_seeds
            << ", L1(PCL, PCL again) on " << scene(0) << " = " << pcl_pcl << ", worst L1(semloc, PCL) = " << worst_ours_pcl
            << ", nearest other scene = " << nearest_other << "\n";
  // semloc and PCL differ by their random samples only: on average as much as two semloc seeds
  EXPECT_LT(mean_ours_pcl, 1.5 * mean_seeds);
  EXPECT_LT(pcl_pcl, 2.5 * mean_seeds);
  EXPECT_GT(nearest_other, 3.0 * worst_ours_pcl);
}

TEST(Esf, TooFewOrDegeneratePointsGiveNoDescriptor) {
  Cloud c;
  EXPECT_TRUE(esf(c).empty());
  PointT p;
  p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 100; ++i) c.push_back(p);
  EXPECT_TRUE(esf(c).empty());
  // one point repeated: no extent
  Cloud same;
  for (int i = 0; i < 100; ++i) {
    PointT q;
    q.x = 1.f;
    q.y = 2.f;
    q.z = 3.f;
    same.push_back(q);
  }
  EXPECT_TRUE(esf(same).empty());
  // two distinct positions: every triple repeats a point, no triangle ever
  // (PCL's ESFEstimation would loop forever here; semloc gives up)
  Cloud two;
  for (int i = 0; i < 100; ++i) {
    PointT q;
    q.x = static_cast<float>(i % 2);
    q.y = q.z = 0.f;
    two.push_back(q);
  }
  EXPECT_TRUE(esf(two).empty());
  // three points of a real triangle are enough
  Cloud tri;
  for (auto [x, y] : {std::pair{0.f, 0.f}, std::pair{1.f, 0.f}, std::pair{0.f, 1.f}}) {
    PointT q;
    q.x = x;
    q.y = y;
    q.z = 0.f;
    tri.push_back(q);
  }
  checkHistogram(esf(tri));
}

TEST(Esf, FeaturePlugin) {
  const auto& info = FeatureRegistry::instance().get("esf");
  auto feat = info.make(resolveParams(info.params, {}, "esf"));
  feat->prepare();
  EXPECT_TRUE(feat->isGlobal());
  EXPECT_EQ(feat->dim(), 640);
  EXPECT_FALSE(feat->needsColor());
  const auto f = loadFrame(test::kinectDir() + "/office1.pcd");
  Normals normals;  // not used by a global feature
  KeypointList none;
  const auto o = feat->compute({f, normals, none});
  ASSERT_EQ(o.keypoint, std::vector<std::int64_t>{-1});
  EXPECT_EQ(o.values, esf(*f.cloud));
  EXPECT_EQ(o.dropped, 0u);
  // another seed through the parameters
  auto feat7 = info.make(resolveParams(info.params, {"seed=7"}, "esf"));
  EXPECT_EQ(feat7->compute({f, normals, none}).values, esf(*f.cloud, 7));
  // all-NaN frame: no descriptor, counted as dropped
  FrameCloud empty;
  empty.path = "all-nan";
  auto c = std::make_shared<Cloud>(640, 480);
  for (auto& p : *c) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  empty.cloud = c;
  const auto e = feat->compute({empty, normals, none});
  EXPECT_TRUE(e.values.empty() && e.keypoint.empty());
  EXPECT_EQ(e.dropped, 1u);
  EXPECT_THROW(info.make(resolveParams(info.params, {"samples=0"}, "esf")), Error);
}

}  // namespace
