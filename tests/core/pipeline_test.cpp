// core/src/pipeline.cpp: encode counts on a hand-made case, cluster on
// descriptors, detect + describe on a real Kinect frame.
#include "semloc/pipeline.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "semloc/error.hpp"
#include "semloc/normals.hpp"
#include "test_support.hpp"

using namespace semloc;

namespace {

DescriptorSet handMade() {
  DescriptorSet d;
  d.sequence = "s";
  d.classes.code = {"A", "B"};
  d.classes.name = {"A", "B"};
  d.frames.id = {"f0", "f1", "f2"};
  d.frames.cloud = {"x", "y", "z"};
  d.frames.label = {0, 1, 0};
  d.detector = "us";
  d.feature = "toy";
  d.dim = 2;
  // frame 0: three near word 0, one near word 2; frame 1: none; frame 2: two near word 1
  d.values = {0.1f, 0.0f, -0.1f, 0.1f, 0.0f, -0.2f, 9.0f, 9.2f, /*f2*/ 5.1f, 4.9f, 4.8f, 5.0f};
  d.offsets = {0, 4, 4, 6};
  d.keypoint = {0, 1, 2, 3, 0, 1};
  d.keypoints = {4, 0, 2};
  d.dropped = {0, 0, 0};
  return d;
}

Dictionary words() {
  Dictionary dict;
  dict.feature = "toy";
  dict.dim = 2;
  dict.k = 3;
  dict.centroids = {0, 0, 5, 5, 9, 9};
  dict.cluster_size = {1, 1, 1};
  return dict;
}

}  // namespace

TEST(Encode, HistogramCountsOnHandMadeCase) {
  auto h = encodeHistograms(handMade(), words(), {});
  ASSERT_EQ(h.histograms.rows, 3u);
  ASSERT_EQ(h.histograms.cols, 3u);
  EXPECT_EQ(h.histograms.data, (std::vector<float>{0.75f, 0.f, 0.25f, 0.f, 0.f, 0.f, 0.f, 1.f, 0.f}));
  EXPECT_EQ(h.descriptors, (std::vector<std::uint64_t>{4, 0, 2}));
  EXPECT_EQ(h.frames.label, (std::vector<std::int32_t>{0, 1, 0}));
  EXPECT_EQ(h.encoding, "bow");
}

TEST(Encode, RejectsADictionaryOfAnotherFeature) {
  auto dict = words();
  dict.feature = "other";
  EXPECT_THROW(encodeHistograms(handMade(), dict, {}), Error);
  dict = words();
  dict.dim = 3;
  EXPECT_THROW(encodeHistograms(handMade(), dict, {}), Error);
}

TEST(Cluster, DictionaryFromDescriptors) {
  KMeansOptions o;
  o.k = 3;
  auto dict = buildDictionary(handMade(), o, {});
  EXPECT_EQ(dict.k, 3u);
  EXPECT_EQ(dict.dim, 2u);
  EXPECT_EQ(dict.samples, 6u);
  EXPECT_EQ(dict.cluster_size[0] + dict.cluster_size[1] + dict.cluster_size[2], 6u);
}

// Detect + describe (us + fpfh) on a real Kinect frame, per-frame parallel,
// identical whatever the thread count.
TEST(DetectDescribe, RealKinectFrameDeterministicAcrossThreads) {
  auto frames = semloc::test::kinectFrames();
  semloc::test::TempDir d("pipeline");
  std::string path = semloc::test::kinectDir() + "/office1.pcd";
  semloc::test::writeText(d / "m.json", R"({"classes":[{"code":"PO"}],"sequences":{"s":[)"
                                        R"({"id":"a","cloud":")" + path + R"(","label":"PO"},)"
                                        R"({"id":"b","cloud":")" + frames.front() + R"(","label":"PO"}]}})");
  auto m = loadManifest(d / "m.json");
  auto det = resolveParams(DetectorRegistry::instance().get("us").params, {"radius=0.08"}, "us");
  auto feat = resolveParams(FeatureRegistry::instance().get("fpfh").params, {}, "fpfh");
  auto normals = resolveParams(normalParamSpecs(), {}, "normals");
  KeypointSet k1, k2;
  DescriptorSet d1, d2;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    k1 = detectSequence(m, "s", "us", det, {});
    d1 = describeKeypoints(k1, m.camera, "fpfh", feat, normals, {});
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    k2 = detectSequence(m, "s", "us", det, {});
    d2 = describeKeypoints(k2, m.camera, "fpfh", feat, normals, {});
  }
  ASSERT_GT(k1.index.size(), 100u);
  EXPECT_EQ(k1.xyz, k2.xyz);
  EXPECT_EQ(d1.values, d2.values);
  EXPECT_EQ(d1.dim, 33u);
  EXPECT_GT(d1.count(), k1.index.size() / 2);
  EXPECT_LE(d1.count() + d1.dropped[0] + d1.dropped[1], k1.index.size() + 0u);
}
