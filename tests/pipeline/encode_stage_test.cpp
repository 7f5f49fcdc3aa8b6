// The encode executable's encoders and pyramid: real Kinect frames through
// detect -> describe -> cluster -> encode --encoder/--pyramid, the same bytes
// with 1 and 2 threads, --help listing the encoders, and each bad input
// refused with its exit code, naming the option or the file, no output left.
#include <gtest/gtest.h>

#include "semloc/schema.hpp"
#include "test_support.hpp"

using namespace semloc::test;

namespace {

/// Two Kinect frames as sequence s (and the same first frame as sequence t):
/// keypoints, descriptors, a K = 8 dictionary in d.
void prepare(const TempDir& d) {
  auto frames = kinectFrames();
  ASSERT_GE(frames.size(), 2u);
  auto seq = [&](int n) {
    std::string s;
    for (int i = 0; i < n; ++i)
      s += std::string(i ? "," : "") + R"({"id":"k)" + std::to_string(i) + R"(","cloud":")" + frames[i] +
           R"(","label":"PO"})";
    return s;
  };
  writeText(d / "m.json", R"({"classes":[{"code":"PO"}],"sequences":{"s":[)" + seq(2) + "],\"t\":[" + seq(2) + "]}}");
  for (const char* s : {"s", "t"}) {
    auto r = run(bin("detect") + " --manifest " + (d / "m.json") + " --sequence " + s +
                 " --detector us --param radius=0.06 --quiet --out " + (d / (std::string("kp-") + s + ".h5")));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  auto r = run(bin("describe") + " --keypoints " + (d / "kp-s.h5") + " --feature fpfh --quiet --out " + (d / "d.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("cluster") + " --descriptors " + (d / "d.h5") + " -k 8 --quiet --out " + (d / "dict.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

std::string encodeCmd(const TempDir& d, const std::string& args, const std::string& out) {
  return bin("encode") + " --descriptors " + (d / "d.h5") + " --dictionary " + (d / "dict.h5") + " --quiet --out " +
         out + " " + args;
}

void expectRefused(const std::string& cmd, int code, const std::string& what, const std::string& out) {
  auto r = run(cmd);
  EXPECT_EQ(r.exit_code, code) << cmd << "\n" << r.output;
  EXPECT_NE(r.output.find(what), std::string::npos) << "must say " << what << ":\n" << r.output;
  EXPECT_FALSE(fs::exists(out)) << out << " left behind";
}

}  // namespace

TEST(EncodeStage, EncodersAndPyramidsAreTheSameBytesWithOneOrTwoThreads) {
  TempDir d("encode-stage");
  prepare(d);
  for (const std::string args : {"--encoder soft --param knn=3 --pyramid spm+depth", "--encoder vlad --pyramid spm",
                                 "--encoder vlad --param intra=false"}) {
    SCOPED_TRACE(args);
    const std::string kp = args.find("--pyramid") != std::string::npos ? " --keypoints " + (d / "kp-s.h5") : "";
    auto r = run(encodeCmd(d, args + kp + " --threads 1", d / "h1.h5"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run(encodeCmd(d, args + kp + " --threads 2 --in-flight 1", d / "h2.h5"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(run("cmp " + (d / "h1.h5") + " " + (d / "h2.h5")).exit_code, 0);
    const auto h = semloc::readHistograms(d / "h1.h5");
    const auto params = semloc::Json::parse(h.prov.params.dump());
    EXPECT_EQ(params["encoding"], semloc::Json::parse(h.recipe)["encoding"]) << "recorded in params and recipe";
    EXPECT_EQ(h.prov.inputs.size(), kp.empty() ? 2u : 3u) << "the keypoints are an input";
  }
  // the default records nothing new: no encoding in the params or the recipe
  auto r = run(encodeCmd(d, "", d / "h0.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto h = semloc::readHistograms(d / "h0.h5");
  EXPECT_FALSE(h.prov.params.contains("encoding"));
  EXPECT_EQ(h.recipe.find("encoding"), std::string::npos);
  r = run(bin("encode") + " --help");
  for (const char* e : {"bow:", "soft:", "vlad:", "--encoder", "--pyramid", "--keypoints"})
    EXPECT_NE(r.output.find(e), std::string::npos) << e << "\n" << r.output;
}

TEST(EncodeStage, BadEncodingsAreRefused) {
  TempDir d("encode-stage");
  prepare(d);
  const std::string out = d / "h.h5";
  expectRefused(encodeCmd(d, "--encoder nope", out), 2, "--encoder 'nope': unknown encoder (known: ", out);
  expectRefused(encodeCmd(d, "--encoder soft --param bogus=1", out), 2, "unknown parameter 'bogus'", out);
  expectRefused(encodeCmd(d, "--pyramid spm", out), 2, "--pyramid spm needs --keypoints", out);
  expectRefused(encodeCmd(d, "--pyramid 2x2x2 --keypoints " + (d / "kp-s.h5"), out), 2, "--pyramid '2x2x2'", out);
  expectRefused(encodeCmd(d, "--pyramid 1x1+depth=3,1 --keypoints " + (d / "kp-s.h5"), out), 2,
                "depth edges must increase", out);
  expectRefused(encodeCmd(d, "--keypoints " + (d / "kp-s.h5"), out), 2, "--keypoints is read only with a --pyramid",
                out);
  expectRefused(encodeCmd(d, "--pyramid spm --keypoints " + (d / "kp-t.h5"), out), 1,
                (d / "kp-t.h5") + ": is sequence 't', the descriptors are of 's'", out);
  expectRefused(encodeCmd(d, "--pyramid spm --keypoints " + (d / "dict.h5"), out), 1, d / "dict.h5", out);
}
