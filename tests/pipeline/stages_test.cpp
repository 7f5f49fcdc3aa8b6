// The stage executables themselves: a real Kinect frame through
// detect -> describe -> cluster -> encode, and each stage's error path on bad
// input (non-zero exit, the file named, no output left behind).
#include <gtest/gtest.h>

#include "semloc/schema.hpp"
#include "test_support.hpp"

using namespace semloc::test;

namespace {

void writeKinectManifest(const TempDir& d) {
  auto frames = kinectFrames();
  std::string seq;
  for (std::size_t i = 0; i < frames.size() && i < 2; ++i)
    seq += std::string(i ? "," : "") + R"({"id":"k)" + std::to_string(i) + R"(","cloud":")" + frames[i] +
           R"(","label":"PO"})";
  writeText(d / "m.json", R"({"classes":[{"code":"PO","name":"Professor Office"}],"sequences":{"s":[)" + seq + "]}}");
}

void expectFailsNaming(const std::string& cmd, const std::string& file, const std::string& out,
                       const std::string& what = "") {
  auto r = run(cmd);
  EXPECT_NE(r.exit_code, 0) << cmd << "\n" << r.output;
  EXPECT_NE(r.output.find(file), std::string::npos) << "error must name " << file << ":\n" << r.output;
  if (!what.empty()) EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << out << " left behind";
  for (const auto& e : fs::directory_iterator(fs::path(out).parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "temporary " << e.path() << " left behind";
}

}  // namespace

TEST(Stages, RealKinectFramesThroughDetectDescribeClusterEncode) {
  TempDir d("stages");
  writeKinectManifest(d);
  auto r = run(bin("detect") + " --manifest " + (d / "m.json") + " --sequence s --detector us --param radius=0.06 --out " +
               (d / "kp.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--detector = us"), std::string::npos) << "options are echoed:\n" << r.output;
  r = run(bin("describe") + " --keypoints " + (d / "kp.h5") + " --feature fpfh --out " + (d / "d.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("cluster") + " --descriptors " + (d / "d.h5") + " -k 8 --out " + (d / "dict.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("encode") + " --descriptors " + (d / "d.h5") + " --dictionary " + (d / "dict.h5") + " --out " +
          (d / "h.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto h = semloc::readHistograms(d / "h.h5");
  ASSERT_EQ(h.histograms.rows, 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    double s = 0;
    for (std::size_t c = 0; c < 8; ++c) s += h.histograms.row(i)[c];
    EXPECT_NEAR(s, 1.0, 1e-5) << "L1-normalized histogram of frame " << i;
    EXPECT_GT(h.descriptors[i], 50u);
  }
  for (const char* f : {"kp.h5", "d.h5", "dict.h5", "h.h5"}) EXPECT_EQ(run("h5dump -H " + (d / f)).exit_code, 0) << f;
}

TEST(Stages, DetectErrors) {
  TempDir d("stages");
  std::string out = d / "kp.h5";
  expectFailsNaming(bin("detect") + " --manifest " + (d / "none.json") + " --sequence s --out " + out,
                    d / "none.json", out);
  writeText(d / "m.json", R"({"classes":[{"code":"PO"}],"sequences":{"s":[{"id":"a","cloud":"missing.pcd"}]}})");
  expectFailsNaming(bin("detect") + " --manifest " + (d / "m.json") + " --sequence s --out " + out,
                    d / "missing.pcd", out, "no such point cloud file");
  writeText(d / "bad.pcd", "this is not a PCD file\n");
  writeText(d / "m2.json", R"({"classes":[{"code":"PO"}],"sequences":{"s":[{"id":"a","cloud":"bad.pcd"}]}})");
  expectFailsNaming(bin("detect") + " --manifest " + (d / "m2.json") + " --sequence s --out " + out, d / "bad.pcd", out);
  expectFailsNaming(bin("detect") + " --manifest " + (d / "m2.json") + " --sequence nope --out " + out, d / "m2.json",
                    out, "no sequence 'nope'");
  auto r = run(bin("detect") + " --manifest " + (d / "m.json") + " --sequence s --detector nope --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("unknown detector 'nope'"), std::string::npos) << r.output;
  r = run(bin("detect") + " --manifest " + (d / "m.json") + " --sequence s --param bogus=1 --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("unknown parameter 'bogus'"), std::string::npos) << r.output;
}

TEST(Stages, DescribeClusterEncodeErrors) {
  TempDir d("stages");
  writeText(d / "junk.h5", "junk");
  std::string out = d / "out.h5";
  expectFailsNaming(bin("describe") + " --keypoints " + (d / "junk.h5") + " --feature fpfh --out " + out,
                    d / "junk.h5", out, "not an HDF5 file");
  expectFailsNaming(bin("cluster") + " --descriptors " + (d / "junk.h5") + " -k 5 --out " + out, d / "junk.h5", out);
  // a keypoints file where descriptors are expected: wrong artifact kind
  semloc::KeypointSet k;
  k.sequence = "s";
  k.classes.code = {"PO"};
  k.classes.name = {"PO"};
  k.frames.id = {"a"};
  k.frames.cloud = {d / "gone.pcd"};
  k.frames.label = {0};
  k.detector = "us";
  k.offsets = {0, 1};
  k.xyz = {0, 0, 1};
  k.index = {0};
  k.response = {0};
  semloc::writeKeypoints(d / "kp.h5", k);
  expectFailsNaming(bin("cluster") + " --descriptors " + (d / "kp.h5") + " -k 5 --out " + out, d / "kp.h5", out,
                    "expected 'descriptors'");
  expectFailsNaming(bin("encode") + " --descriptors " + (d / "kp.h5") + " --dictionary " + (d / "kp.h5") +
                        " --out " + out,
                    d / "kp.h5", out);
  // keypoints whose cloud has gone: describe names the cloud
  expectFailsNaming(bin("describe") + " --keypoints " + (d / "kp.h5") + " --feature fpfh --out " + out,
                    d / "gone.pcd", out);
  // too few descriptors for k
  semloc::DescriptorSet ds;
  static_cast<semloc::SequenceHeader&>(ds) = k;
  ds.detector = "us";
  ds.feature = "fpfh";
  ds.dim = 2;
  ds.offsets = {0, 2};
  ds.values = {1, 2, 3, 4};
  ds.keypoint = {0, 0};
  ds.keypoints = {1};
  ds.dropped = {0};
  semloc::writeDescriptors(d / "d.h5", ds);
  expectFailsNaming(bin("cluster") + " --descriptors " + (d / "d.h5") + " -k 5 --out " + out, d / "d.h5", out,
                    "2 descriptors < K = 5");  // a gap: exit 3, the cause in <out>.gap
}

// Progress: under a pipe (not a terminal) plain lines every ~10 % and a final
// totals line; nothing with --quiet. Output identical with and without it.
TEST(Stages, ProgressLinesAndQuiet) {
  TempDir d("progress");
  const auto frames = kinectFrames();
  std::string seq;
  for (std::size_t i = 0; i < frames.size(); ++i)
    seq += std::string(i ? "," : "") + R"({"id":"k)" + std::to_string(i) + R"(","cloud":")" + frames[i] +
           R"(","label":"PO"})";
  writeText(d / "m.json", R"({"classes":[{"code":"PO"}],"sequences":{"s":[)" + seq + "]}}");
  auto r = run(bin("detect") + " --manifest " + (d / "m.json") + " --sequence s --detector us --out " + (d / "a.h5") +
               " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("detect: 1/7 frames (14 %)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frames/s, ETA "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("detect: done 7 frames in "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << "no in-place updates when stderr is not a terminal";
  r = run(bin("detect") + " --quiet --in-flight 1 --manifest " + (d / "m.json") +
          " --sequence s --detector us --out " + (d / "b.h5") + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("frames/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("detect: wrote"), std::string::npos) << "the result line stays:\n" << r.output;
  EXPECT_EQ(readText(d / "a.h5"), readText(d / "b.h5")) << "--quiet and --in-flight change no byte";
}

// Integers are decimals: CLI11 alone reads 050 as 40 and 0x10 as 16.
TEST(Stages, IntegerOptionsAreDecimalOnly) {
  TempDir d("decimal");
  for (const char* k : {"050", "0x10", "1e2"}) {
    auto r = run(bin("cluster") + " --descriptors x.h5 -k " + k + " --out " + (d / "dict.h5") + " 2>&1");
    EXPECT_NE(r.exit_code, 0) << k << ": " << r.output;
    EXPECT_NE(r.output.find(k), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d / "dict.h5"));
  }
  auto r = run(bin("detect") + " --threads 02 --manifest m.json --sequence s --out " + (d / "k.h5") + " 2>&1");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("leading zero"), std::string::npos) << r.output;
}

// The chain is checked, not only recorded: histograms encoded with another
// dictionary of the same feature and K are refused by the model.
TEST(Stages, ClassifyRefusesHistogramsOfAnotherDictionary) {
  TempDir d("stages");
  semloc::DescriptorSet ds;
  ds.sequence = "s";
  ds.classes.code = {"CR", "HA"};
  ds.classes.name = {"Corridor", "Hall"};
  ds.detector = "us";
  ds.feature = "fpfh";
  ds.dim = 2;
  ds.offsets = {0};
  for (int f = 0; f < 12; ++f) {
    ds.frames.id.push_back("f" + std::to_string(f));
    ds.frames.cloud.push_back(d / ("f" + std::to_string(f) + ".pcd"));
    ds.frames.label.push_back(f % 2);
    for (int k = 0; k < 10; ++k) {
      ds.values.push_back(float((f % 2) * 5 + k % 3));
      ds.values.push_back(float((k * 7 + f) % 11));
      ds.keypoint.push_back(k);
    }
    ds.offsets.push_back(ds.keypoint.size());
    ds.keypoints.push_back(10);
    ds.dropped.push_back(0);
  }
  semloc::writeDescriptors(d / "d.h5", ds);
  for (const char* seed : {"1", "2"}) {
    auto r = run(bin("cluster") + " --descriptors " + (d / "d.h5") + " -k 4 --seed " + seed + " --out " +
                 (d / (std::string("dict") + seed + ".h5")) + " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run(bin("encode") + " --descriptors " + (d / "d.h5") + " --dictionary " +
            (d / (std::string("dict") + seed + ".h5")) + " --out " + (d / (std::string("h") + seed + ".h5")) +
            " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  ASSERT_FALSE(sameBytes(d / "dict1.h5", d / "dict2.h5")) << "the two seeds must give two dictionaries";
  auto r = run(bin("train") + " --histograms " + (d / "h1.h5") + " --classifier knn --out " + (d / "model.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("classify") + " --model " + (d / "model.h5") + " --histograms " + (d / "h1.h5") + " --out " +
          (d / "ok.h5") + " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  expectFailsNaming(bin("classify") + " --model " + (d / "model.h5") + " --histograms " + (d / "h2.h5") + " --out " +
                        (d / "bad.h5"),
                    d / "h2.h5", d / "bad.h5", "encoded with dictionary");
}

// describe says in one line when it drops most keypoints, and why.
TEST(Stages, DescribeWarnsWhenMostKeypointsAreDropped) {
  TempDir d("stages");
  writeKinectManifest(d);
  auto r = run(bin("detect") + " --manifest " + (d / "m.json") + " --sequence s --out " + (d / "kp.h5") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("describe") + " --keypoints " + (d / "kp.h5") + " --feature fpfh --param radius=0.004 --out " +
          (d / "tiny.h5") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(countOf(r.output, "warning:"), 1u) << r.output;
  EXPECT_NE(r.output.find("within radius 0.004 m"), std::string::npos) << r.output;
  r = run(bin("describe") + " --keypoints " + (d / "kp.h5") + " --feature fpfh --out " + (d / "ok.h5") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("warning:"), std::string::npos) << r.output;
}
