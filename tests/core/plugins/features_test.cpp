// The local feature plug-ins (fpfh, pfh, pfhrgb, shot, shotcolor, narf) on
// the keypoints of every detector on the real Kinect frames (at half
// resolution: the sweep), and against PCL on office1 at full resolution.
#include <gtest/gtest.h>
#include <pcl/common/point_tests.h>

#include <pcl/features/narf.h>
#include <pcl/features/pfhrgb.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <map>
#include <numeric>

#include "semloc/cloud.hpp"
#include "semloc/error.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/normals.hpp"
#include "semloc/plugins.hpp"
#include "half_frames.hpp"
#include "test_support.hpp"

namespace {

using namespace semloc;

struct Expect {
  const char* name;
  int dim;
  bool color;
};
const Expect kFeatures[] = {{"fpfh", 33, false},  {"pfh", 125, false}, {"pfhrgb", 250, true},
                            {"shot", 352, false}, {"shotcolor", 1344, true}, {"narf", 36, false}};
const char* kDetectors[] = {"us", "harris3d", "narf"};

template <class Base>
std::unique_ptr<Base> make(const std::string& name, const std::vector<std::string>& overrides = {}) {
  const auto& info = Registry<Base>::instance().get(name);
  auto p = info.make(resolveParams(info.params, overrides, name));
  p->prepare();
  return p;
}

struct FrameData {
  FrameCloud frame;
  std::shared_ptr<const Normals> normals;
  /// The keypoints of detector `det`, detected when first asked for (narf
  /// takes seconds on a VGA frame: a test that needs harris3d's only does not wait for it).
  const KeypointList& keypoints(const std::string& det) const {
    auto it = keypoints_.find(det);
    if (it == keypoints_.end()) it = keypoints_.emplace(det, make<Detector>(det)->detect(frame)).first;
    return it->second;
  }

 private:
  mutable std::map<std::string, KeypointList> keypoints_;
};

// Each frame loaded (at half resolution: tests/support/half_frames.hpp) and
// its normals computed once; the keypoints of a detector once.
const FrameData& data(const std::string& path, bool half = false) {
  static std::map<std::pair<std::string, bool>, FrameData> cache;
  auto it = cache.find({path, half});
  if (it != cache.end()) return it->second;
  FrameData d;
  d.frame = half ? test::halfResolution(loadFrame(path)) : loadFrame(path);
  d.normals = computeNormals(d.frame, resolveParams(normalParamSpecs(), {}, "normals"));
  return cache.emplace(std::make_pair(path, half), std::move(d)).first->second;
}

// Every output property that does not depend on the feature's definition.
void checkOutput(const Expect& e, const KeypointList& kps, const FeatureOutput& o) {
  const auto n = o.keypoint.size();
  ASSERT_EQ(o.values.size(), n * static_cast<std::size_t>(e.dim));
  for (float v : o.values) ASSERT_TRUE(std::isfinite(v));
  std::vector<int> per_kp(kps.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_GE(o.keypoint[i], 0);
    ASSERT_LT(static_cast<std::size_t>(o.keypoint[i]), kps.size());
    if (i) ASSERT_LE(o.keypoint[i - 1], o.keypoint[i]) << "descriptors in keypoint order";
    per_kp[static_cast<std::size_t>(o.keypoint[i])]++;
  }
  const auto described = static_cast<std::size_t>(std::count_if(per_kp.begin(), per_kp.end(), [](int c) { return c > 0; }));
  EXPECT_EQ(described + o.dropped, kps.size()) << "every keypoint is described or dropped";
  if (std::string(e.name) != "narf")
    for (int c : per_kp) ASSERT_LE(c, 1);
  // what the descriptor's definition guarantees
  for (std::size_t i = 0; i < n; ++i) {
    const float* v = o.values.data() + i * static_cast<std::size_t>(e.dim);
    const std::string name = e.name;
    if (name == "fpfh") {  // three sub-histograms of 11 bins, each summing to 100
      for (int h = 0; h < 3; ++h) ASSERT_NEAR(std::accumulate(v + 11 * h, v + 11 * h + 11, 0.0), 100.0, 0.05);
    } else if (name == "pfh") {
      const double sum = std::accumulate(v, v + 125, 0.0);  // 100 unless coincident points skipped pairs
      ASSERT_LE(sum, 100.05);
      ASSERT_GE(sum, 99.0);
    } else if (name == "pfhrgb") {  // shape and colour halves each sum to 100 (ordered pairs count twice)
      const double shape = std::accumulate(v, v + 125, 0.0), colour = std::accumulate(v + 125, v + 250, 0.0);
      ASSERT_LE(shape, 200.1);
      ASSERT_GE(shape, 198.0);
      ASSERT_NEAR(colour, shape, 0.05);
    } else if (name == "shot" || name == "shotcolor") {  // unit L2 norm
      double s = 0;
      for (int k = 0; k < e.dim; ++k) s += double(v[k]) * v[k];
      ASSERT_NEAR(std::sqrt(s), 1.0, 1e-3);
    } else if (name == "narf") {  // beams in [-0.5, 0.5]
      for (int k = 0; k < 36; ++k) ASSERT_LE(std::abs(v[k]), 0.5f + 1e-5f);
    }
  }
}

bool same(const FeatureOutput& a, const FeatureOutput& b) {
  return a.keypoint == b.keypoint && a.dropped == b.dropped && a.values.size() == b.values.size() &&
         std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(float)) == 0;
}

TEST(Features, RegisteredWithTheirDimensions) {
  for (const auto& e : kFeatures) {
    SCOPED_TRACE(e.name);
    auto f = make<Feature>(e.name);
    EXPECT_EQ(f->dim(), e.dim);
    EXPECT_EQ(f->needsColor(), e.color);
    EXPECT_FALSE(f->isGlobal());
  }
}

// harris3d and narf keypoints: every feature on every frame. us keypoints
// (thousands to tens of thousands): each feature on a different frame, so
// every frame is described after us at least once. Half resolution: at
// 640x480 the 91 descriptions took two and a half minutes on 2 cores, for the
// same checks.
TEST(Features, EveryDetectorAndFeatureOnTheRealFrames) {
  const auto frames = test::kinectFrames();
  ASSERT_FALSE(frames.empty()) << "no Kinect frames in " << test::kinectDir();
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    const auto& d = data(frames[fi], true);
    for (const char* det : kDetectors) {
      const auto& kps = d.keypoints(det);
      const auto nfeat = sizeof(kFeatures) / sizeof(kFeatures[0]);
      for (std::size_t k = 0; k < nfeat; ++k) {
        const auto& e = kFeatures[k];
        if (std::string(det) == "us" && fi % nfeat != k) continue;  // feature k on frames k, k+6, ...
        SCOPED_TRACE(std::string(det) + " + " + e.name + " on " + frames[fi]);
        const auto t0 = std::chrono::steady_clock::now();
        const auto o = make<Feature>(e.name)->compute({d.frame, *d.normals, kps});
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::cout << "[ feature  ] " << det << "+" << e.name << " " << frames[fi].substr(frames[fi].rfind('/') + 1)
                  << ": " << kps.size() << " keypoints, " << o.keypoint.size() << " descriptors, " << o.dropped
                  << " dropped, " << s << " s\n";
        checkOutput(e, kps, o);
        if (kps.size() > 20) EXPECT_GT(o.keypoint.size(), kps.size() / 2) << "most keypoints are described";
      }
    }
  }
}

TEST(Features, Deterministic) {
  const auto frames = test::kinectFrames();
  ASSERT_FALSE(frames.empty());
  const auto& d = data(test::kinectDir() + "/office1.pcd");
  for (const auto& e : kFeatures) {
    SCOPED_TRACE(e.name);
    const auto& kps = d.keypoints("harris3d");
    ASSERT_GT(kps.size(), 100u);
    EXPECT_TRUE(same(make<Feature>(e.name)->compute({d.frame, *d.normals, kps}),
                     make<Feature>(e.name)->compute({d.frame, *d.normals, kps})));
  }
}

TEST(Features, NoKeypointsAndAllNaNFramesGiveEmptyOutput) {
  FrameCloud f;
  f.path = "all-nan";
  f.has_color = true;
  auto c = std::make_shared<Cloud>(640, 480);
  for (auto& p : *c) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  c->is_dense = false;
  f.cloud = c;
  const auto normals = computeNormals(f, resolveParams(normalParamSpecs(), {}, "normals"));
  KeypointList none;
  // a keypoint off the cloud (index -1) in an empty frame
  KeypointList lost;
  lost.xyz = {0.f, 0.f, 1.f};
  lost.index = {-1};
  lost.response = {0.f};
  for (const auto& e : kFeatures) {
    SCOPED_TRACE(e.name);
    auto feat = make<Feature>(e.name);
    FeatureOutput o;
    ASSERT_NO_THROW(o = feat->compute({f, *normals, none}));
    EXPECT_TRUE(o.values.empty() && o.keypoint.empty());
    EXPECT_EQ(o.dropped, 0u);
    ASSERT_NO_THROW(o = feat->compute({f, *normals, lost}));
    EXPECT_TRUE(o.values.empty() && o.keypoint.empty());
    EXPECT_EQ(o.dropped, 1u);
  }
}

TEST(Features, KeypointsWithAnEmptyNeighbourhoodAreDropped) {
  const auto& d = data(test::kinectDir() + "/office1.pcd");
  // 3 real keypoints around one far away from every point (PFHRGB would give zeros there)
  const auto& h = d.keypoints("harris3d");
  ASSERT_GE(h.size(), 3u);
  KeypointList k;
  for (std::size_t i : {0, 1}) {
    k.xyz.insert(k.xyz.end(), h.xyz.begin() + 3 * i, h.xyz.begin() + 3 * i + 3);
    k.index.push_back(h.index[i]);
    k.response.push_back(h.response[i]);
  }
  k.xyz.insert(k.xyz.end(), {50.f, 50.f, 50.f});
  k.index.push_back(-1);
  k.response.push_back(0.f);
  k.xyz.insert(k.xyz.end(), h.xyz.begin() + 6, h.xyz.begin() + 9);
  k.index.push_back(h.index[2]);
  k.response.push_back(h.response[2]);
  for (const auto& e : kFeatures) {
    SCOPED_TRACE(e.name);
    const auto o = make<Feature>(e.name)->compute({d.frame, *d.normals, k});
    checkOutput(e, k, o);
    EXPECT_GE(o.dropped, 1u);
    for (auto kp : o.keypoint) EXPECT_NE(kp, 2) << "the far keypoint has no descriptor";
  }
}

TEST(Features, SurfaceVoxelZeroIsPclExact) {
  // surface_voxel=0: the descriptor is PCL's own on every valid point of the frame
  const auto& d = data(test::kinectDir() + "/office1.pcd");
  const auto& h = d.keypoints("harris3d");
  KeypointList k;
  for (std::size_t i = 0; i < std::min<std::size_t>(h.size(), 25); ++i) {
    k.xyz.insert(k.xyz.end(), h.xyz.begin() + 3 * i, h.xyz.begin() + 3 * i + 3);
    k.index.push_back(h.index[i]);
    k.response.push_back(h.response[i]);
  }
  const auto o = make<Feature>("pfhrgb", {"surface_voxel=0"})->compute({d.frame, *d.normals, k});
  checkOutput(kFeatures[2], k, o);
  // plain PCL: the valid points (finite xyz and normal) as search surface
  auto surf = std::make_shared<Cloud>();
  auto norms = std::make_shared<Normals>();
  for (std::size_t i = 0; i < d.frame.cloud->size(); ++i) {
    const auto& n = (*d.normals)[i];
    if (pcl::isFinite((*d.frame.cloud)[i]) && std::isfinite(n.normal_x)) {
      surf->push_back((*d.frame.cloud)[i]);
      norms->push_back(n);
    }
  }
  auto kpc = std::make_shared<Cloud>();
  for (auto i : k.index) kpc->push_back((*d.frame.cloud)[static_cast<std::size_t>(i)]);
  pcl::PFHRGBEstimation<PointT, pcl::Normal, pcl::PFHRGBSignature250> est;
  est.setInputCloud(kpc);
  est.setSearchSurface(surf);
  est.setInputNormals(norms);
  est.setSearchMethod(std::make_shared<pcl::search::KdTree<PointT>>());
  est.setRadiusSearch(0.05);
  pcl::PointCloud<pcl::PFHRGBSignature250> ref;
  est.compute(ref);
  ASSERT_EQ(ref.size(), k.size());
  for (std::size_t j = 0; j < o.keypoint.size(); ++j) {
    const auto kp = static_cast<std::size_t>(o.keypoint[j]);
    for (int b = 0; b < 250; ++b) ASSERT_NEAR(o.values[j * 250 + b], ref[kp].histogram[b], 1e-4f) << kp << " " << b;
  }
  // and the default (thinned surface) stays close to it
  const auto t = make<Feature>("pfhrgb")->compute({d.frame, *d.normals, k});
  ASSERT_EQ(t.keypoint, o.keypoint);
  double l1 = 0, l1_other = 0;
  for (std::size_t j = 0; j < t.keypoint.size(); ++j)
    for (int b = 0; b < 250; ++b) {
      l1 += std::abs(t.values[j * 250 + b] - o.values[j * 250 + b]);
      const auto other = (j + 1) % t.keypoint.size();
      l1_other += std::abs(o.values[other * 250 + b] - o.values[j * 250 + b]);
    }
  EXPECT_LT(l1, l1_other) << "thinned vs exact descriptors closer than descriptors of different keypoints";
}

TEST(Features, BadParametersThrow) {
  for (const auto& e : kFeatures) {
    const std::string key = std::string(e.name) == "narf" ? "support_size" : "radius";
    const auto& info = FeatureRegistry::instance().get(e.name);
    EXPECT_THROW(info.make(resolveParams(info.params, {key + "=-1"}, e.name)), Error) << e.name;
  }
}

}  // namespace

// narf describes its keypoints in parallel blocks: the output is PCL's serial
// loop (pcl::Narf::extractFromRangeImageAndAddToList per keypoint, in order),
// byte for byte, with 1 and with 2 threads.
TEST(Features, NarfInParallelIsPclsSerialLoop) {
  const auto& d = data(test::kinectDir() + "/office1.pcd", /*half=*/true);
  const KeypointList& all = d.keypoints("us");
  KeypointList kps;  // every 7th us keypoint, and one not on a pixel (index -1)
  for (std::size_t i = 0; i < all.size(); i += 7) {
    kps.xyz.insert(kps.xyz.end(), all.xyz.begin() + 3 * i, all.xyz.begin() + 3 * i + 3);
    kps.index.push_back(kps.size() % 5 == 4 ? -1 : all.index[i]);
    kps.response.push_back(all.response[i]);
  }
  ASSERT_GT(kps.size(), 500u);
  auto f = make<Feature>("narf");
  FeatureOutput one, two;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    one = f->compute(FeatureInput{d.frame, *d.normals, kps});
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    two = f->compute(FeatureInput{d.frame, *d.normals, kps});
  }
  EXPECT_TRUE(same(one, two));
  // PCL's loop, serial
  auto ri = makeRangeImage(d.frame);
  std::vector<float> values;
  std::vector<std::int64_t> keypoint;
  std::size_t dropped = 0;
  const Cloud& c = *d.frame.cloud;
  for (std::size_t i = 0; i < kps.size(); ++i) {
    float x, y;
    if (kps.index[i] >= 0) {
      x = static_cast<float>(kps.index[i] % c.width);
      y = static_cast<float>(kps.index[i] / c.width);
    } else {
      ri->getImagePoint(Eigen::Vector3f(kps.xyz[3 * i], kps.xyz[3 * i + 1], kps.xyz[3 * i + 2]), x, y);
    }
    std::vector<pcl::Narf*> list;
    pcl::Narf::extractFromRangeImageAndAddToList(*ri, x, y, 36, 0.20f, true, list);
    bool any = false;
    for (pcl::Narf* n : list) {
      if (allFinite(n->getDescriptor(), 36)) {
        values.insert(values.end(), n->getDescriptor(), n->getDescriptor() + 36);
        keypoint.push_back(static_cast<std::int64_t>(i));
        any = true;
      }
      delete n;
    }
    dropped += !any;
  }
  EXPECT_EQ(one.keypoint, keypoint);
  EXPECT_EQ(one.dropped, dropped);
  ASSERT_EQ(one.values.size(), values.size());
  EXPECT_EQ(std::memcmp(one.values.data(), values.data(), values.size() * sizeof(float)), 0);
  EXPECT_GT(one.keypoint.size(), kps.size() / 2) << "most keypoints described";
}
