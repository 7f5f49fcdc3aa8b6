// semloc's own radius normals (nativeRadiusNormals, normal_backend=native)
// against pcl::NormalEstimation with a sorted kd-tree, on crops of the real
// Kinect frames and on unorganized clouds with NaN points.
#include <gtest/gtest.h>
#include <pcl/common/point_tests.h>
#include <pcl/features/normal_3d.h>
#include <pcl/search/kdtree.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "semloc/cloud.hpp"
#include "semloc/error.hpp"
#include "semloc/normals.hpp"
#include "test_support.hpp"

namespace {

using namespace semloc;

Params normalParams(const std::vector<std::string>& overrides = {}) {
  return resolveParams(normalParamSpecs(), overrides, "normals");
}

bool finiteNormal(const pcl::Normal& n) {
  return std::isfinite(n.normal_x) && std::isfinite(n.normal_y) && std::isfinite(n.normal_z);
}

// The w x h window at (u0, v0) of an organized cloud, still organized (NaNs kept).
Cloud::Ptr crop(const Cloud& c, unsigned u0, unsigned v0, unsigned w, unsigned h) {
  auto out = std::make_shared<Cloud>(w, h);
  for (unsigned v = 0; v < h; ++v)
    for (unsigned u = 0; u < w; ++u) out->at(u, v) = c.at(u0 + u, v0 + v);
  out->is_dense = false;
  return out;
}

// PCL's normals as a PCL user computes them: NormalEstimation, sorted kd-tree, radius r, viewpoint 0.
Normals pclNormals(const Cloud::Ptr& c, double r) {
  pcl::NormalEstimation<PointT, pcl::Normal> ne;
  ne.setInputCloud(c);
  ne.setSearchMethod(std::make_shared<pcl::search::KdTree<PointT>>());
  ne.setRadiusSearch(r);
  ne.setViewPoint(0.f, 0.f, 0.f);
  Normals out;
  ne.compute(out);
  return out;
}

struct Diff {
  std::size_t finite = 0, nan = 0, bit_equal = 0;
  double max_diff = 0;
};

// Same NaN set, every difference <= 1e-5; counts how many are bit for bit.
Diff compare(const Normals& ours, const Normals& ref, const std::string& what) {
  Diff d;
  EXPECT_EQ(ours.size(), ref.size()) << what;
  for (std::size_t i = 0; i < std::min(ours.size(), ref.size()); ++i) {
    const auto& a = ours[i];
    const auto& b = ref[i];
    EXPECT_EQ(finiteNormal(a), finiteNormal(b)) << what << " point " << i;
    if (!finiteNormal(b) || !finiteNormal(a)) {
      EXPECT_TRUE(std::isnan(a.normal_x) && std::isnan(a.normal_y) && std::isnan(a.normal_z)) << what << " " << i;
      ++d.nan;
      continue;
    }
    ++d.finite;
    for (int k = 0; k < 3; ++k) d.max_diff = std::max(d.max_diff, double(std::abs(a.normal[k] - b.normal[k])));
    d.max_diff = std::max(d.max_diff, double(std::abs(a.curvature - b.curvature)));
    d.bit_equal += std::memcmp(a.normal, b.normal, 3 * sizeof(float)) == 0 &&
                   std::memcmp(&a.curvature, &b.curvature, sizeof(float)) == 0;
  }
  EXPECT_LE(d.max_diff, 1e-5) << what;
  return d;
}

Normals native(const Cloud& c, double r) {
  Normals n;
  nativeRadiusNormals(c, r, n);
  return n;
}

TEST(RadiusNormals, EqualPclOnRealFrameCrops) {
  // a room view (2-5 m) and a close table-top view (~1 m), radii from "mostly
  // fewer than 3 neighbours" to large
  struct Case {
    const char* file;
    unsigned u0, v0, w, h;
  };
  for (const Case& k : {Case{"office1.pcd", 240, 180, 160, 120}, Case{"table_scene_mug_stereo_textured.pcd", 280, 220, 80, 60},
                        Case{"five_people.pcd", 0, 0, 100, 80}}) {
    const auto f = loadFrame(test::kinectDir() + "/" + k.file);
    const auto c = crop(*f.cloud, k.u0, k.v0, k.w, k.h);
    for (double r : {0.012, 0.03, 0.08}) {
      const std::string what = std::string(k.file) + " r=" + std::to_string(r);
      SCOPED_TRACE(what);
      const auto d = compare(native(*c, r), pclNormals(c, r), what);
      EXPECT_EQ(d.bit_equal, d.finite) << what << ": " << d.finite - d.bit_equal << " not bit for bit";
      EXPECT_GT(d.finite, 0u) << what;
      if (r > 0.01) EXPECT_GT(d.finite, countFinite(*c) / 2) << what;
    }
  }
  // the small radius leaves room-scale points without 3 neighbours: the NaN set is tested, not empty
  const auto f = loadFrame(test::kinectDir() + "/office1.pcd");
  const auto c = crop(*f.cloud, 240, 180, 160, 120);
  const auto d = compare(native(*c, 0.012), pclNormals(c, 0.012), "office1 r=0.012");
  EXPECT_GT(d.nan, c->size() - countFinite(*c)) << "no finite point without 3 neighbours";
  EXPECT_GT(d.finite, 100u);
}

TEST(RadiusNormals, EqualPclOnUnorganizedCloudsWithNaNs) {
  // a noisy half-sphere and a plane, shuffled, with NaN and Inf points
  // between them, height 1; plus coincident points
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.f, 0.002f);
  std::uniform_real_distribution<float> uni(-1.f, 1.f);
  auto c = std::make_shared<Cloud>();
  for (int i = 0; i < 6000; ++i) {
    PointT p;
    if (i % 3 == 0) {
      float a = uni(rng), b = uni(rng), z = uni(rng);
      const float n = std::sqrt(a * a + b * b + z * z) + 1e-6f;
      p.x = 0.3f * a / n + noise(rng);
      p.y = 0.3f * b / n + noise(rng);
      p.z = 1.5f + 0.3f * std::abs(z) / n;
    } else {
      p.x = 0.5f * uni(rng);
      p.y = 0.5f * uni(rng);
      p.z = 1.2f + 0.2f * p.x + noise(rng);
    }
    c->push_back(p);
    if (i % 97 == 0) c->push_back(p);  // a duplicate: distance 0 to another index
    if (i % 50 == 0) {
      PointT q;
      q.x = q.y = q.z = std::numeric_limits<float>::quiet_NaN();
      c->push_back(q);
    }
    if (i % 211 == 0) {
      PointT q = p;
      q.y = std::numeric_limits<float>::infinity();
      c->push_back(q);
    }
  }
  c->width = static_cast<std::uint32_t>(c->size());
  c->height = 1;
  c->is_dense = false;
  for (double r : {0.01, 0.05, 0.2}) {
    const std::string what = "unorganized r=" + std::to_string(r);
    const auto d = compare(native(*c, r), pclNormals(c, r), what);
    EXPECT_EQ(d.bit_equal, d.finite) << what;
    EXPECT_GT(d.finite, 1000u) << what;
    EXPECT_GT(d.nan, 120u) << what;  // at least the NaN / Inf points
  }
}

TEST(RadiusNormals, AllNaNAndEmptyClouds) {
  auto c = std::make_shared<Cloud>(4, 3);
  for (auto& p : c->points) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  const auto n = native(*c, 0.03);
  ASSERT_EQ(n.size(), 12u);
  EXPECT_EQ(n.width, 4u);
  EXPECT_EQ(n.height, 3u);
  for (const auto& x : n.points) EXPECT_TRUE(std::isnan(x.normal_x) && std::isnan(x.curvature));
  EXPECT_EQ(native(Cloud(), 0.03).size(), 0u);
}

TEST(RadiusNormals, SameBytesAtOneAndTwoThreadsAndAsThePclBackend) {
  const auto f = loadFrame(test::kinectDir() + "/frame_20121214T142255.814212.pcd");
  FrameCloud small;
  small.path = f.path;
  small.cloud = crop(*f.cloud, 220, 140, 200, 150);
  small.has_color = f.has_color;
  const auto p = normalParams({"normal_method=radius"});
  std::vector<std::shared_ptr<const Normals>> runs;
  for (int threads : {1, 2}) {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    runs.push_back(computeNormals(small, p));
  }
  const auto pcl = computeNormals(small, normalParams({"normal_method=radius", "normal_backend=pcl"}));
  ASSERT_EQ(runs[0]->size(), small.cloud->size());
  for (const auto& other : {runs[1], pcl}) {
    ASSERT_EQ(other->size(), runs[0]->size());
    EXPECT_EQ(std::memcmp(other->points.data(), runs[0]->points.data(), runs[0]->size() * sizeof(pcl::Normal)), 0);
  }
  // auto on an unorganized cloud takes the radius path too
  FrameCloud flat = small;
  auto cc = std::make_shared<Cloud>(*small.cloud);
  cc->width = static_cast<std::uint32_t>(cc->size());
  cc->height = 1;
  flat.cloud = cc;
  const auto a = computeNormals(flat, normalParams());
  ASSERT_EQ(a->size(), runs[0]->size());
  EXPECT_EQ(std::memcmp(a->points.data(), runs[0]->points.data(), a->size() * sizeof(pcl::Normal)), 0);
}

TEST(RadiusNormals, BadBackendIsRefused) {
  const auto e = test::errorOf([] { checkNormalParams(normalParams({"normal_backend=flann"})); });
  EXPECT_NE(e.find("normal_backend"), std::string::npos) << e;
  EXPECT_NE(e.find("flann"), std::string::npos) << e;
  FrameCloud f;
  f.path = "frame-x.pcd";
  f.cloud = std::make_shared<Cloud>(3, 1);
  const auto e2 = test::errorOf([&] { computeNormals(f, normalParams({"normal_method=radius", "normal_backend=x"})); });
  EXPECT_NE(e2.find("frame-x.pcd"), std::string::npos) << e2;
  EXPECT_NE(e2.find("normal_backend"), std::string::npos) << e2;
  // a recipe recorded before normal_backend existed (no such key) means native
  Json old = normalParams({"normal_method=radius"}).json();
  old.erase("normal_backend");
  FrameCloud g;
  g.path = "g";
  g.cloud = crop(*loadFrame(test::kinectDir() + "/office1.pcd").cloud, 300, 200, 40, 30);
  EXPECT_NO_THROW(checkNormalParams(Params(old)));
  const auto n_old = computeNormals(g, Params(old));
  const auto n_new = computeNormals(g, normalParams({"normal_method=radius"}));
  EXPECT_EQ(std::memcmp(n_old->points.data(), n_new->points.data(), n_old->size() * sizeof(pcl::Normal)), 0);
}

}  // namespace
