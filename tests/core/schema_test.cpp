// HDF5 round trip of every per-frame artifact and the dictionary; the readers'
// checks; atomic writing.
#include "semloc/schema.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "test_support.hpp"

using namespace semloc;
using semloc::test::TempDir;

namespace {

void fillHeader(SequenceHeader& h, const std::string& stage) {
  h.prov.stage = stage;
  h.prov.params = {{"radius", 0.03}, {"name", "x"}};
  h.prov.inputs = Json::array({{{"path", "m.json"}, {"xxh3_64", "0123456789abcdef"}}});
  h.sequence = "train";
  h.classes.code = {"CR", "TO"};
  h.classes.name = {"Corridor", "Toilet"};
  h.frames.id = {"f0", "f1", "f2"};
  h.frames.cloud = {"a.pcd", "b.pcd", "c.pcd"};
  h.frames.label = {0, 1, -1};
}

void expectHeader(const SequenceHeader& a, const SequenceHeader& b) {
  EXPECT_EQ(a.prov.stage, b.prov.stage);
  EXPECT_EQ(a.prov.params, b.prov.params);
  EXPECT_EQ(a.prov.inputs, b.prov.inputs);
  EXPECT_EQ(b.prov.version, SEMLOC_VERSION);
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.classes.code, b.classes.code);
  EXPECT_EQ(a.classes.name, b.classes.name);
  EXPECT_EQ(a.frames.id, b.frames.id);
  EXPECT_EQ(a.frames.cloud, b.frames.cloud);
  EXPECT_EQ(a.frames.label, b.frames.label);
}

KeypointSet sampleKeypoints() {
  KeypointSet k;
  fillHeader(k, "detect");
  k.detector = "us";
  k.offsets = {0, 2, 2, 3};  // frame 1 has none: empty, not missing
  k.xyz = {0, 0, 1, 1, 2, 3, 4, 5, 6};
  k.index = {10, 20, -1};
  k.response = {0.5f, 0.25f, 0.f};
  return k;
}

}  // namespace

TEST(Schema, KeypointsRoundTrip) {
  TempDir d("schema");
  auto k = sampleKeypoints();
  writeKeypoints(d / "kp.h5", k);
  auto r = readKeypoints(d / "kp.h5");
  expectHeader(k, r);
  EXPECT_EQ(r.detector, "us");
  EXPECT_EQ(r.offsets, k.offsets);
  EXPECT_EQ(r.xyz, k.xyz);
  EXPECT_EQ(r.index, k.index);
  EXPECT_EQ(r.response, k.response);
  EXPECT_EQ(artifactKind(d / "kp.h5"), "keypoints");
}

TEST(Schema, DescriptorsDictionaryHistogramsPredictionsRoundTrip) {
  TempDir d("schema");
  DescriptorSet ds;
  fillHeader(ds, "describe");
  ds.detector = "us";
  ds.feature = "fpfh";
  ds.dim = 2;
  ds.offsets = {0, 1, 1, 3};
  ds.values = {1, 2, 3, 4, 5, 6};
  ds.keypoint = {0, 0, 1};
  ds.keypoints = {2, 0, 3};
  ds.dropped = {1, 0, 1};
  writeDescriptors(d / "d.h5", ds);
  auto rd = readDescriptors(d / "d.h5");
  expectHeader(ds, rd);
  EXPECT_EQ(rd.values, ds.values);
  EXPECT_EQ(rd.keypoint, ds.keypoint);
  EXPECT_EQ(rd.keypoints, ds.keypoints);
  EXPECT_EQ(rd.dropped, ds.dropped);
  EXPECT_EQ(rd.dim, 2u);

  Dictionary dict;
  dict.prov.stage = "cluster";
  dict.detector = "us";
  dict.feature = "fpfh";
  dict.dim = 2;
  dict.k = 3;
  dict.centroids = {1, 2, 3, 4, 5, 6};
  dict.cluster_size = {4, 5, 6};
  dict.seed = 9;
  dict.iterations = 12;
  dict.samples = 15;
  dict.inertia = 1.25;
  writeDictionary(d / "dict.h5", dict);
  auto rdict = readDictionary(d / "dict.h5");
  EXPECT_EQ(rdict.centroids, dict.centroids);
  EXPECT_EQ(rdict.cluster_size, dict.cluster_size);
  EXPECT_EQ(rdict.seed, 9u);
  EXPECT_EQ(rdict.iterations, 12u);
  EXPECT_EQ(rdict.samples, 15u);
  EXPECT_DOUBLE_EQ(rdict.inertia, 1.25);

  HistogramSet h;
  fillHeader(h, "encode");
  h.encoding = "bow";
  h.detector = "us";
  h.feature = "fpfh";
  h.histograms.rows = 3;
  h.histograms.cols = 2;
  h.histograms.data = {0.5f, 0.5f, 0, 0, 1, 0};
  h.descriptors = {2, 0, 1};
  writeHistograms(d / "h.h5", h);
  auto rh = readHistograms(d / "h.h5");
  expectHeader(h, rh);
  EXPECT_EQ(rh.histograms.data, h.histograms.data);
  EXPECT_EQ(rh.histograms.rows, 3u);
  EXPECT_EQ(rh.histograms.cols, 2u);
  EXPECT_EQ(rh.descriptors, h.descriptors);
  EXPECT_EQ(rh.encoding, "bow");

  PredictionArtifact p;
  fillHeader(p, "classify");
  p.classifier = "knn";
  p.predictions.label = {0, 1, 1};
  p.predictions.score_kind = "votes";
  p.predictions.scores.rows = 3;
  p.predictions.scores.cols = 2;
  p.predictions.scores.data = {1, 0, 0, 1, 0.25f, 0.75f};
  writePredictions(d / "p.h5", p);
  auto rp = readPredictions(d / "p.h5");
  expectHeader(p, rp);
  EXPECT_EQ(rp.predictions.label, p.predictions.label);
  EXPECT_EQ(rp.predictions.scores.data, p.predictions.scores.data);
  EXPECT_EQ(rp.predictions.score_kind, "votes");
  EXPECT_EQ(rp.classifier, "knn");
}

TEST(Schema, EqualContentGivesIdenticalBytes) {
  TempDir d("schema");
  auto k = sampleKeypoints();
  writeKeypoints(d / "a.h5", k);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // HDF5 timestamps have 1 s resolution
  writeKeypoints(d / "b.h5", k);
  EXPECT_TRUE(semloc::test::sameBytes(d / "a.h5", d / "b.h5"));
}

TEST(Schema, ReadersRejectWrongKindAndBrokenFiles) {
  TempDir d("schema");
  writeKeypoints(d / "kp.h5", sampleKeypoints());
  try {
    readDescriptors(d / "kp.h5");
    FAIL();
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find(d / "kp.h5"), std::string::npos);
    EXPECT_NE(msg.find("is a 'keypoints' artifact, expected 'descriptors'"), std::string::npos) << msg;
  }
  semloc::test::writeText(d / "junk.h5", "not hdf5 at all");
  EXPECT_THROW(readKeypoints(d / "junk.h5"), Error);
  EXPECT_THROW(readKeypoints(d / "missing.h5"), Error);

  // inconsistent CSR offsets are caught
  auto k = sampleKeypoints();
  k.offsets = {0, 2, 1, 3};
  writeKeypoints(d / "bad.h5", k);
  try {
    readKeypoints(d / "bad.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("offsets"), std::string::npos) << e.what();
  }
}

TEST(H5Writer, NothingAppearsUntilCommitAndAbandonedWritesLeaveNoFile) {
  TempDir d("schema");
  {
    H5Writer w(d / "x.h5");
    w.root().attr("a", std::int64_t{1});
    EXPECT_FALSE(semloc::test::fs::exists(d / "x.h5"));
  }  // destroyed without commit
  EXPECT_FALSE(semloc::test::fs::exists(d / "x.h5"));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : semloc::test::fs::directory_iterator(d.path())) ++files;
  EXPECT_EQ(files, 0u) << "temporary file left behind";
  {
    H5Writer w(d / "x.h5");
    w.root().attr("a", std::int64_t{1});
    w.commit();
  }
  EXPECT_TRUE(semloc::test::fs::exists(d / "x.h5"));
}
