// core/pipeline: encode counts on a hand-made case, cluster from a streamed
// sample, detect + describe on real Kinect frames, byte-identical outputs.
#include "semloc/pipeline.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <filesystem>
#include <random>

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


/// handMade() as a descriptors file in d.
std::string handMadeFile(const semloc::test::TempDir& d) {
  const std::string p = d / "hand.h5";
  writeDescriptors(p, handMade());
  return p;
}

}  // namespace

TEST(Encode, HistogramCountsOnHandMadeCase) {
  semloc::test::TempDir d("encode");
  auto t = encodeHistograms(handMadeFile(d), words(), {}, d / "h.h5");
  EXPECT_EQ(t.frames, 3u);
  EXPECT_EQ(t.descriptors, 6u);
  EXPECT_EQ(t.empty_frames, 1u);
  auto h = readHistograms(d / "h.h5");
  ASSERT_EQ(h.histograms.rows, 3u);
  ASSERT_EQ(h.histograms.cols, 3u);
  EXPECT_EQ(h.histograms.data, (std::vector<float>{0.75f, 0.f, 0.25f, 0.f, 0.f, 0.f, 0.f, 1.f, 0.f}));
  EXPECT_EQ(h.descriptors, (std::vector<std::uint64_t>{4, 0, 2}));
  EXPECT_EQ(h.frames.label, (std::vector<std::int32_t>{0, 1, 0}));
  EXPECT_EQ(h.encoding, "bow");
}

TEST(Encode, RejectsADictionaryOfAnotherFeatureAndWritesNothing) {
  semloc::test::TempDir d("encode");
  const auto in = handMadeFile(d);
  auto dict = words();
  dict.feature = "other";
  EXPECT_THROW(encodeHistograms(in, dict, {}, d / "h.h5"), Error);
  dict = words();
  dict.dim = 3;
  EXPECT_THROW(encodeHistograms(in, dict, {}, d / "h.h5"), Error);
  EXPECT_FALSE(std::filesystem::exists(d / "h.h5"));
}

TEST(Cluster, DictionaryFromDescriptorsFile) {
  semloc::test::TempDir d("cluster");
  KMeansOptions o;
  o.k = 3;
  auto dict = buildDictionary(handMadeFile(d), o, {});
  EXPECT_EQ(dict.k, 3u);
  EXPECT_EQ(dict.dim, 2u);
  EXPECT_EQ(dict.samples, 6u);
  EXPECT_EQ(dict.cluster_size[0] + dict.cluster_size[1] + dict.cluster_size[2], 6u);
  o.k = 7;
  EXPECT_THROW(buildDictionary(d / "hand.h5", o, {}), Error);  // 6 descriptors < k
}

// The streamed sample (drawn block by block from the file) is the sample the
// in-memory k-means draws from the same rows: same dictionary.
TEST(Cluster, StreamedSampleEqualsInMemorySample) {
  semloc::test::TempDir d("cluster");
  DescriptorSet big = handMade();
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.f, 1.f);
  const std::size_t frames = 3, per = 20000;
  big.frames.id = {"a", "b", "c"};
  big.values.clear();
  big.keypoint.clear();
  big.offsets = {0};
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t j = 0; j < per; ++j) {
      big.values.push_back(g(rng) + float(j % 5));
      big.values.push_back(g(rng));
      big.keypoint.push_back(static_cast<std::int64_t>(j));
    }
    big.offsets.push_back(big.keypoint.size());
  }
  big.keypoints = {per, per, per};
  writeDescriptors(d / "big.h5", big);
  KMeansOptions o;
  o.k = 5;
  o.max_samples = 7000;
  o.seed = 11;
  auto streamed = buildDictionary(d / "big.h5", o, {});
  auto mem = kmeans(big.values.data(), big.count(), 2, o);
  EXPECT_EQ(streamed.samples, 7000u);
  EXPECT_EQ(streamed.centroids, mem.centroids);
  EXPECT_EQ(streamed.inertia, mem.inertia);
}

TEST(SelectionSampler, TakesExactlyWantInOrderAndUniformly) {
  std::vector<int> hits(100, 0);
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    SelectionSampler s(100, 10, seed);
    int taken = 0;
    for (int i = 0; i < 100; ++i)
      if (s.take()) {
        ++hits[i];
        ++taken;
      }
    ASSERT_EQ(taken, 10);
    EXPECT_FALSE(s.take());  // beyond total
  }
  // each index is taken with probability 0.1: 200 of 2000 expected, sd ~13.4
  for (int h : hits) {
    EXPECT_GT(h, 130);
    EXPECT_LT(h, 270);
  }
  SelectionSampler all(5, 9, 1);  // want > total: everything
  int n = 0;
  for (int i = 0; i < 5; ++i) n += all.take();
  EXPECT_EQ(n, 5);
}

// Detect + describe (us + fpfh) on real Kinect frames: the files are
// byte-identical whatever the thread count and the number of frames in flight.
TEST(DetectDescribe, RealKinectFramesByteIdenticalAcrossThreadsAndInFlight) {
  auto frames = semloc::test::kinectFrames();
  semloc::test::TempDir d("pipeline");
  std::string path = semloc::test::kinectDir() + "/office1.pcd";
  std::string list;
  for (std::size_t i = 0; i < 3; ++i)
    list += std::string(i ? "," : "") + R"({"id":"f)" + std::to_string(i) + R"(","cloud":")" + frames[i] +
            R"(","label":"PO"})";
  semloc::test::writeText(d / "m.json", R"({"classes":[{"code":"PO"}],"sequences":{"s":[)" + list + "]}}");
  auto m = loadManifest(d / "m.json");
  auto det = resolveParams(DetectorRegistry::instance().get("us").params, {"radius=0.08"}, "us");
  auto feat = resolveParams(FeatureRegistry::instance().get("fpfh").params, {}, "fpfh");
  auto normals = resolveParams(normalParamSpecs(), {}, "normals");
  struct Run {
    int threads;
    std::size_t in_flight;
  };
  const Run runs[] = {{1, 1}, {2, 0}, {2, 5}};
  std::vector<std::string> kp_bytes, desc_bytes;
  StageTotals t;
  for (const auto& r : runs) {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, r.threads);
    StreamOptions so;
    so.in_flight = r.in_flight;
    const std::string tag = std::to_string(r.threads) + "-" + std::to_string(r.in_flight);
    detectSequence(m, "s", "us", det, {}, d / ("k" + tag + ".h5"), so);
    t = describeKeypoints(d / ("k" + tag + ".h5"), m.camera, "fpfh", feat, normals, {}, d / ("d" + tag + ".h5"), so);
    kp_bytes.push_back(semloc::test::readText(d / ("k" + tag + ".h5")));
    desc_bytes.push_back(semloc::test::readText(d / ("d" + tag + ".h5")));
  }
  for (std::size_t i = 1; i < kp_bytes.size(); ++i) {
    EXPECT_EQ(kp_bytes[0], kp_bytes[i]) << "keypoints differ in run " << i;
    EXPECT_EQ(desc_bytes[0], desc_bytes[i]) << "descriptors differ in run " << i;
  }
  auto k = readKeypoints(d / "k1-1.h5");
  auto ds = readDescriptors(d / "d1-1.h5");
  ASSERT_GT(k.index.size(), 100u);
  EXPECT_EQ(ds.dim, 33u);
  EXPECT_EQ(t.keypoints, k.index.size());
  EXPECT_EQ(t.descriptors, ds.count());
  EXPECT_GT(ds.count(), k.index.size() / 2);
  EXPECT_EQ(ds.count() + ds.dropped[0] + ds.dropped[1] + ds.dropped[2], k.index.size());
}
