// semloc::computeNormals on the real Kinect frames and on synthetic clouds.
#include <gtest/gtest.h>
#include <pcl/common/point_tests.h>
#include <pcl/features/integral_image_normal.h>

#include <cmath>
#include <cstring>
#include <limits>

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

FrameCloud syntheticFrame(Cloud::Ptr c) {
  FrameCloud f;
  f.path = "synthetic";
  f.cloud = c;
  f.has_color = false;
  return f;
}

// An organized 640x480 view of the tilted plane z = 1.5 + 0.3 x, seen by a Kinect.
Cloud::Ptr tiltedPlane() {
  auto c = std::make_shared<Cloud>(640, 480);
  const Camera cam;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const double rx = (u - cam.cx) / cam.fx, ry = (v - cam.cy) / cam.fy;
      const double z = 1.5 / (1.0 - 0.3 * rx);  // ray (rx z, ry z, z) meets the plane
      auto& p = c->at(u, v);
      p.x = static_cast<float>(rx * z);
      p.y = static_cast<float>(ry * z);
      p.z = static_cast<float>(z);
    }
  c->is_dense = true;
  return c;
}

TEST(Normals, SpecsAreNamedNormalStar) {
  for (const auto& s : normalParamSpecs()) EXPECT_EQ(s.name.rfind("normal_", 0), 0u) << s.name;
}

TEST(Normals, RealFramesOrganizedUnitOrientedNaNWhereUndefined) {
  const auto frames = test::kinectFrames();
  ASSERT_FALSE(frames.empty()) << "no Kinect frames in " << test::kinectDir();
  for (const auto& path : frames) {
    SCOPED_TRACE(path);
    const auto f = loadFrame(path);
    const auto n = computeNormals(f, normalParams());
    ASSERT_EQ(n->size(), f.cloud->size());
    EXPECT_EQ(n->width, f.cloud->width);
    EXPECT_EQ(n->height, f.cloud->height);
    std::size_t finite = 0, towards = 0;
    for (std::size_t i = 0; i < n->size(); ++i) {
      const auto& nn = (*n)[i];
      const auto& p = (*f.cloud)[i];
      if (!finiteNormal(nn)) {
        EXPECT_TRUE(std::isnan(nn.normal_x) && std::isnan(nn.normal_y) && std::isnan(nn.normal_z)) << i;
        continue;
      }
      ASSERT_TRUE(pcl::isFinite(p)) << "normal at a NaN point " << i;
      ++finite;
      EXPECT_NEAR(nn.getNormalVector3fMap().norm(), 1.0f, 1e-3f);
      towards += nn.getNormalVector3fMap().dot(p.getVector3fMap()) <= 0.f;
    }
    const auto valid = countFinite(*f.cloud);
    EXPECT_GT(finite, valid / 2) << finite << " normals for " << valid << " points";
    EXPECT_EQ(towards, finite) << "normals must face the sensor";
  }
}

TEST(Normals, TiltedPlaneGivesItsNormal) {
  const auto f = syntheticFrame(tiltedPlane());
  const Eigen::Vector3f expect = Eigen::Vector3f(0.3f, 0.f, -1.f).normalized();  // towards the origin
  for (const std::string m : {"auto", "integral"}) {
    for (const std::string est : {"covariance", "average_3d_gradient", "average_depth_change", "simple_3d_gradient"}) {
      SCOPED_TRACE(m + " " + est);
      const auto n = computeNormals(f, normalParams({"normal_method=" + m, "normal_integral=" + est}));
      std::size_t finite = 0;
      for (const auto& nn : *n) {
        if (!finiteNormal(nn)) continue;
        ++finite;
        // average_depth_change is the roughest of PCL's estimators
        ASSERT_GT(nn.getNormalVector3fMap().dot(expect), est == "average_depth_change" ? 0.98f : 0.999f);
      }
      EXPECT_GT(finite, n->size() * 8 / 10);
    }
  }
}

TEST(Normals, RadiusMethodOnUnorganizedCloud) {
  // every 4th column and row of the plane as an unorganized cloud: auto -> radius search
  auto full = tiltedPlane();
  auto c = std::make_shared<Cloud>();
  for (int v = 0; v < 480; v += 4)
    for (int u = 0; u < 640; u += 4) c->push_back(full->at(u, v));
  PointT nanp;
  nanp.x = nanp.y = nanp.z = std::numeric_limits<float>::quiet_NaN();
  c->push_back(nanp);
  c->is_dense = false;
  const auto f = syntheticFrame(c);
  EXPECT_THROW(computeNormals(f, normalParams({"normal_method=integral"})), Error);
  const auto n = computeNormals(f, normalParams({"normal_radius=0.05"}));
  ASSERT_EQ(n->size(), c->size());
  EXPECT_EQ(n->height, 1u);
  EXPECT_FALSE(finiteNormal(n->back()));
  const Eigen::Vector3f expect = Eigen::Vector3f(0.3f, 0.f, -1.f).normalized();
  std::size_t finite = 0;
  for (const auto& nn : *n)
    if (finiteNormal(nn)) {
      ++finite;
      EXPECT_GT(nn.getNormalVector3fMap().dot(expect), 0.999f);
    }
  EXPECT_GT(finite, (c->size() - 1) * 9 / 10);
}

TEST(Normals, RadiusAgreesWithIntegralOnARealFrame) {
  // a close-range frame (office1 lies 4-5 m away, where the Kinect's depth
  // steps of several cm make 3 cm normals meaningless) thinned to every 2nd
  // pixel (unorganized): radius normals vs the integral-image normals of the
  // same points mostly agree
  const auto frames = test::kinectFrames();
  ASSERT_FALSE(frames.empty());
  const auto f = loadFrame(test::kinectDir() + "/table_scene_mug_stereo_textured.pcd");
  const auto ni = computeNormals(f, normalParams());
  auto c = std::make_shared<Cloud>();
  std::vector<std::size_t> src;
  for (std::uint32_t v = 0; v < f.cloud->height; v += 2)
    for (std::uint32_t u = 0; u < f.cloud->width; u += 2) {
      c->push_back(f.cloud->at(u, v));
      src.push_back(v * f.cloud->width + u);
    }
  c->is_dense = false;
  const auto nr = computeNormals(syntheticFrame(c), normalParams({"normal_method=radius", "normal_radius=0.03"}));
  std::size_t both = 0, agree = 0;
  for (std::size_t k = 0; k < c->size(); ++k) {
    const auto &a = (*nr)[k], &b = (*ni)[src[k]];
    if (!finiteNormal(a) || !finiteNormal(b)) continue;
    ++both;
    agree += a.getNormalVector3fMap().dot(b.getNormalVector3fMap()) > std::cos(20.0 * M_PI / 180.0);
  }
  EXPECT_GT(both, 10000u);
  EXPECT_GT(agree, both * 8 / 10) << agree << " of " << both;
}

TEST(Normals, AllNaNCloudGivesAllNaN) {
  auto c = std::make_shared<Cloud>(640, 480);
  for (auto& p : *c) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  c->is_dense = false;
  for (const std::string m : {"auto", "integral", "radius"}) {
    const auto n = computeNormals(syntheticFrame(c), normalParams({"normal_method=" + m}));
    ASSERT_EQ(n->size(), c->size());
    for (const auto& nn : *n) ASSERT_FALSE(finiteNormal(nn));
  }
}

TEST(Normals, Deterministic) {
  const auto frames = test::kinectFrames();
  ASSERT_FALSE(frames.empty());
  const auto f = loadFrame(frames.front());
  const auto a = computeNormals(f, normalParams());
  FrameCloud g = f;  // the same cloud, a fresh memo: computed again
  g.normals_memo = std::make_shared<FrameCloud::NormalsMemo>();
  const auto b = computeNormals(g, normalParams());
  ASSERT_NE(a.get(), b.get());
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t i = 0; i < a->size(); ++i) {
    const float va[4] = {(*a)[i].normal_x, (*a)[i].normal_y, (*a)[i].normal_z, (*a)[i].curvature};
    const float vb[4] = {(*b)[i].normal_x, (*b)[i].normal_y, (*b)[i].normal_z, (*b)[i].curvature};
    ASSERT_EQ(std::memcmp(va, vb, sizeof va), 0) << i;
  }
}

TEST(Normals, MemoizedPerFrameAndParameters) {
  // a detector and a feature asking for the same normals of one frame get one computation
  const auto f = syntheticFrame(tiltedPlane());
  const auto a = computeNormals(f, normalParams());
  EXPECT_EQ(computeNormals(f, normalParams()).get(), a.get());
  const FrameCloud copy = f;  // copies share the memo
  EXPECT_EQ(computeNormals(copy, normalParams()).get(), a.get());
  // other normal parameters: computed, and remembered in turn
  const auto b = computeNormals(f, normalParams({"normal_smoothing=5"}));
  EXPECT_NE(b.get(), a.get());
  EXPECT_EQ(computeNormals(f, normalParams({"normal_smoothing=5"})).get(), b.get());
  // parameters other than normal_* (a detector's own) do not matter
  Json j = normalParams({"normal_smoothing=5"}).json();
  j["radius"] = 0.07;
  EXPECT_EQ(computeNormals(f, Params(j)).get(), b.get());
}

TEST(Normals, BadParametersThrowNamingTheFrame) {
  const auto f = syntheticFrame(tiltedPlane());
  for (const std::string bad : {"normal_method=sideways", "normal_integral=magic", "normal_smoothing=0",
                                "normal_max_depth_change=-1"}) {
    try {
      computeNormals(f, normalParams({bad}));
      ADD_FAILURE() << bad << " accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("synthetic"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(computeNormals(f, normalParams({"normal_method=radius", "normal_radius=0"})), Error);
}

}  // namespace

namespace {

// The covariance-matrix normals run PCL's pixel loop in parallel: they must be
// PCL's own, bit for bit, whatever the thread count.
TEST(Normals, IntegralCovarianceInParallelIsPclBitForBit) {
  for (const auto& path : semloc::test::kinectFrames()) {
    const auto f = semloc::loadFrame(path);
    for (const char* smoothing : {"10", "4.5"}) {
      const auto ours = semloc::computeNormals(f, normalParams({std::string("normal_smoothing=") + smoothing}));
      pcl::IntegralImageNormalEstimation<semloc::PointT, pcl::Normal> ne;
      ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
      ne.setNormalSmoothingSize(std::stof(smoothing));
      ne.setMaxDepthChangeFactor(0.02f);
      ne.setInputCloud(f.cloud);
      semloc::Normals ref;
      ne.compute(ref);
      ASSERT_EQ(ref.size(), ours->size());
      std::size_t finite = 0;
      for (std::size_t i = 0; i < ref.size(); ++i) {
        const auto& a = (*ours)[i];
        const auto& b = ref[i];
        const bool fb = finiteNormal(b) && pcl::isFinite((*f.cloud)[i]);  // semloc's strict NaN convention
        ASSERT_EQ(finiteNormal(a), fb) << path << " point " << i;
        if (!fb) continue;
        ++finite;
        ASSERT_EQ(std::memcmp(a.normal, b.normal, 3 * sizeof(float)), 0) << path << " point " << i;
        ASSERT_EQ(std::memcmp(&a.curvature, &b.curvature, sizeof(float)), 0) << path << " point " << i;
      }
      EXPECT_GT(finite, ref.size() / 4) << path;
    }
  }
}

// semloc keeps PCL's estimator and the normals' buffer per thread from frame
// to frame (their pages are reused): frames of changing content and size in a
// row, and a frame again, still give PCL's normals bit for bit, and normals
// still held are never overwritten.
TEST(Normals, KeptEstimatorAcrossFramesOfChangingSizeIsPclBitForBit) {
  const auto frames = semloc::test::kinectFrames();
  ASSERT_GE(frames.size(), 2u);
  auto crop = [](const semloc::FrameCloud& f, unsigned w, unsigned h) {
    auto c = std::make_shared<Cloud>(w, h);
    for (unsigned v = 0; v < h; ++v)
      for (unsigned u = 0; u < w; ++u) c->at(u, v) = f.cloud->at(100 + u, 60 + v);
    semloc::FrameCloud g = f;
    g.cloud = c;
    return g;
  };
  auto a = semloc::loadFrame(frames[0]);
  auto b = semloc::loadFrame(frames[1]);
  a.normals_memo = b.normals_memo = nullptr;  // computed anew each time
  const std::vector<semloc::FrameCloud> seq = {a, crop(a, 320, 240), b, crop(b, 400, 300), crop(a, 320, 240), a};
  std::shared_ptr<const Normals> held;  // the first frame's, kept while the others are computed
  Normals first_copy;
  for (std::size_t s = 0; s < seq.size(); ++s) {
    const auto& f = seq[s];
    const auto ours = semloc::computeNormals(f, normalParams());
    if (s == 0) {
      held = ours;
      first_copy = *ours;
    }
    pcl::IntegralImageNormalEstimation<semloc::PointT, pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
    ne.setNormalSmoothingSize(10.f);
    ne.setMaxDepthChangeFactor(0.02f);
    ne.setInputCloud(f.cloud);
    semloc::Normals ref;
    ne.compute(ref);
    ASSERT_EQ(ref.size(), ours->size()) << "frame " << s;
    ASSERT_EQ(ours->width, f.cloud->width);
    std::size_t finite = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const auto& x = (*ours)[i];
      const auto& y = ref[i];
      const bool fy = finiteNormal(y) && pcl::isFinite((*f.cloud)[i]);
      ASSERT_EQ(finiteNormal(x), fy) << "frame " << s << " point " << i;
      if (!fy) continue;
      ++finite;
      ASSERT_EQ(std::memcmp(x.normal, y.normal, 3 * sizeof(float)), 0) << "frame " << s << " point " << i;
      ASSERT_EQ(std::memcmp(&x.curvature, &y.curvature, sizeof(float)), 0) << "frame " << s << " point " << i;
    }
    EXPECT_GT(finite, ref.size() / 4) << "frame " << s;
  }
  ASSERT_EQ(held->size(), first_copy.size());
  EXPECT_EQ(std::memcmp(held->points.data(), first_copy.points.data(), first_copy.size() * sizeof(pcl::Normal)), 0);
}

}  // namespace
