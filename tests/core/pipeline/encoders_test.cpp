// core/pipeline encoders: the bow plug-in is the old encodeFrame bit for bit
// and the default encode is unchanged; soft, vlad and the spatial pyramid
// against an independent numpy implementation (encoders_reference.py) on
// real Kinect frames; the thread count changes no byte; the recipe carries the
// encoding, which localize reads back from a model file and encodes a live
// frame with, float for float encode's row.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>
#include <random>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/localize.hpp"
#include "semloc/normals.hpp"
#include "semloc/pipeline.hpp"
#include "test_support.hpp"

using namespace semloc;
using test::errorOf;

namespace {

/// encodeFrame as it was before encoders were plug-ins (commit fcf2935).
std::vector<float> oldEncodeFrame(const float* x, std::size_t rows, const Dictionary& dict) {
  const std::size_t k = dict.k;
  std::vector<std::uint32_t> label(rows);
  assignNearest(x, rows, dict.centroids.data(), k, dict.dim, label.data());
  std::vector<std::uint64_t> count(k, 0);
  for (auto l : label) ++count[l];
  std::vector<float> row(k, 0.f);
  if (rows == 0) return row;
  for (std::size_t c = 0; c < k; ++c) row[c] = static_cast<float>(double(count[c]) / double(rows));
  return row;
}

/// Three real Kinect frames: us keypoints, fpfh descriptors, a K = 6 dictionary.
class Encoders : public ::testing::Test {
 protected:
  void SetUp() override {
    auto frames = test::kinectFrames();
    ASSERT_GE(frames.size(), 3u);
    std::string list;
    for (std::size_t i = 0; i < 3; ++i)
      list += std::string(i ? "," : "") + R"({"id":"f)" + std::to_string(i) + R"(","cloud":")" + frames[i] +
              R"(","label":")" + (i == 1 ? "CR" : "PO") + R"("})";
    test::writeText(d / "m.json", R"({"classes":[{"code":"PO"},{"code":"CR"}],"sequences":{"s":[)" + list + "]}}");
    m = loadManifest(d / "m.json");
    frame_paths.assign(frames.begin(), frames.begin() + 3);
    det = resolveParams(DetectorRegistry::instance().get("us").params, {"radius=0.08"}, "us");
    feat = resolveParams(FeatureRegistry::instance().get("fpfh").params, {}, "fpfh");
    normals = resolveParams(normalParamSpecs(), {}, "normals");
    Provenance pk;  // as detect records it: the recipe (and so localize) takes the detector's parameters from it
    pk.params["detector_params"] = det.json();
    detectSequence(m, "s", "us", det, pk, d / "k.h5");
    describeKeypoints(d / "k.h5", m.camera, "fpfh", feat, normals, {}, d / "d.h5");
    KMeansOptions o;
    o.k = 6;
    dict = buildDictionary(d / "d.h5", o, {});
    writeDictionary(d / "dict.h5", dict);
  }

  /// encodes d.h5 with `encoder`, `params`, `pyramid` into `out`, returns its path
  std::string encode(const std::string& out, const std::string& encoder, const std::vector<std::string>& params,
                     const std::string& pyramid) {
    const auto spec = EncodingSpec::make(encoder, params, pyramid);
    encodeHistograms(d / "d.h5", dict, {}, d / out, {}, spec, spec.pyramid.none() ? "" : d / "k.h5");
    return d / out;
  }

  test::TempDir d{"encoders"};
  Manifest m;
  std::vector<std::string> frame_paths;
  Params det, feat, normals;
  Dictionary dict;
};

}  // namespace

TEST(EncoderPlugins, BowIsTheOldEncodeFrameBitForBit) {
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  for (auto [rows, k, dim] : {std::tuple<std::size_t, std::uint32_t, std::uint32_t>{0, 3, 5}, {1, 1, 4}, {37, 5, 33},
                              {700, 50, 250}, {1500, 200, 153}}) {
    Dictionary dict;
    dict.k = k;
    dict.dim = dim;
    dict.centroids.resize(std::size_t(k) * dim);
    for (auto& v : dict.centroids) v = g(rng);
    std::vector<float> x(rows * dim);
    for (auto& v : x) v = g(rng) * 1.5f;
    auto bow = EncoderRegistry::instance().get("bow").make(Params{});
    bow->prepare(dict);
    ASSERT_EQ(bow->dim(), k);
    EXPECT_TRUE(bow->nonNegative());
    std::vector<float> got(k, -1.f);
    bow->encode(x.data(), rows, got.data());
    const auto want = oldEncodeFrame(x.data(), rows, dict);
    EXPECT_EQ(0, std::memcmp(got.data(), want.data(), k * sizeof(float))) << rows << " x " << k << " x " << dim;
    EXPECT_EQ(encodeFrame(x.data(), rows, dict), want);
  }
}

TEST(EncoderPlugins, ParametersAreCheckedAndNamed) {
  EXPECT_NE(errorOf([] { EncodingSpec::make("fisherman", {}, "none"); }).find("--encoder 'fisherman': unknown encoder (known: "),
            std::string::npos);
  EXPECT_NE(errorOf([] { EncodingSpec::make("bow", {"knn=3"}, "none"); }).find("encoder bow"), std::string::npos);
  EXPECT_NE(errorOf([] { EncodingSpec::make("soft", {"knn=0"}, "none"); }).find("knn"), std::string::npos);
  EXPECT_NE(errorOf([] { EncodingSpec::make("soft", {"sigma=-1"}, "none"); }).find("sigma"), std::string::npos);
  EXPECT_NE(errorOf([] { EncodingSpec::make("vlad", {"power=0"}, "none"); }).find("power must be > 0"), std::string::npos);
  EXPECT_NE(errorOf([] { EncodingSpec::make("vlad", {}, "3y3"); }).find("--pyramid '3y3'"), std::string::npos);
  const auto s = EncodingSpec::make("soft", {"knn=3"}, "spm");
  EXPECT_EQ(s.toJson().dump(), R"({"encoder":"soft","params":{"knn":3,"sigma":0.0},"pyramid":"1x1,2x2,1x3"})");
  EXPECT_EQ(EncodingSpec::fromJson(s.toJson(), "x").toJson(), s.toJson());
  EXPECT_TRUE(EncodingSpec{}.plain());
  EXPECT_FALSE(EncodingSpec::make("bow", {}, "1x1").plain());
}

// The default encode (no encoding given) and an explicit bow without a
// pyramid write the same bytes; the recipe is the dictionary's, without an
// "encoding" key. bow over a 1x1 pyramid is the same rows, recorded as such.
TEST_F(Encoders, DefaultEncodeIsPlainBowByteForByte) {
  encodeHistograms(d / "d.h5", dict, {}, d / "default.h5");
  encode("bow.h5", "bow", {}, "none");
  EXPECT_TRUE(test::sameBytes(d / "default.h5", d / "bow.h5"));
  const auto h = readHistograms(d / "default.h5");
  EXPECT_EQ(h.encoding, "bow");
  EXPECT_EQ(h.recipe, dict.recipe);
  EXPECT_EQ(h.recipe.find("\"encoding\""), std::string::npos);
  const auto one = readHistograms(encode("one.h5", "bow", {}, "1x1"));
  EXPECT_EQ(one.histograms.data, h.histograms.data);
  EXPECT_EQ(Json::parse(one.recipe)["encoding"],
            Json::parse(R"({"encoder":"bow","params":{},"pyramid":"1x1"})"));
}

TEST_F(Encoders, SoftVladAndPyramidsMatchNumpy) {
  struct Case {
    std::string encoder;
    std::vector<std::string> params;
    std::string pyramid;
    std::size_t width;
  };
  const std::size_t K = 6, D = 33;
  const std::vector<Case> cases = {{"bow", {}, "spm", 8 * K},
                                   {"soft", {}, "none", K},
                                   {"soft", {"knn=3", "sigma=20"}, "none", K},
                                   {"soft", {"knn=1"}, "2x2", 4 * K},
                                   {"soft", {}, "spm+depth=1.5", 16 * K},
                                   {"vlad", {}, "none", K * D},
                                   {"vlad", {"power=1", "intra=false"}, "none", K * D},
                                   {"vlad", {}, "spm", 8 * K * D},
                                   {"vlad", {}, "1x3+depth", 9 * K * D}};
  int n = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.encoder + " " + c.pyramid);
    const std::string h = encode("h" + std::to_string(n++) + ".h5", c.encoder, c.params, c.pyramid);
    EXPECT_EQ(readHistograms(h).histograms.cols, c.width);
    EXPECT_EQ(readHistograms(h).encoding, c.encoder);
    const auto r = test::run("/usr/bin/python3 " + test::sourceDir() + "/tests/core/pipeline/encoders_reference.py " +
                             (d / "d.h5") + " " + (d / "dict.h5") + " " + h +
                             (c.pyramid == "none" ? "" : " " + (d / "k.h5")));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("0 frames off"), std::string::npos) << r.output;
  }
}

// soft's rows sum to 1, knn = 1 is bow's hard assignment; vlad's rows have
// unit L2 norm and every word's block too (intra) before the global norm.
TEST_F(Encoders, SoftAndVladNormalizations) {
  const auto bow = readHistograms(encode("b.h5", "bow", {}, "none"));
  const auto hard = readHistograms(encode("s1.h5", "soft", {"knn=1"}, "none"));
  for (std::size_t j = 0; j < bow.histograms.data.size(); ++j)
    EXPECT_NEAR(hard.histograms.data[j], bow.histograms.data[j], 1e-6) << j;
  const auto soft = readHistograms(encode("s.h5", "soft", {}, "none"));
  const auto vlad = readHistograms(encode("v.h5", "vlad", {}, "none"));
  for (std::size_t i = 0; i < 3; ++i) {
    double s = 0, v = 0;
    for (std::size_t j = 0; j < soft.histograms.cols; ++j) s += soft.histograms.row(i)[j];
    for (std::size_t j = 0; j < vlad.histograms.cols; ++j) v += double(vlad.histograms.row(i)[j]) * vlad.histograms.row(i)[j];
    EXPECT_NEAR(s, 1.0, 1e-6);
    EXPECT_NEAR(v, 1.0, 1e-6);
  }
}

TEST_F(Encoders, ThreadCountChangesNoByte) {
  for (const auto& [e, p] : {std::pair<std::string, std::string>{"soft", "spm+depth"}, {"vlad", "spm"}, {"bow", "2x2"}}) {
    SCOPED_TRACE(e + " " + p);
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      encode("t1.h5", e, {}, p);
    }
    {
      tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
      const auto spec = EncodingSpec::make(e, {}, p);
      StreamOptions so;
      so.in_flight = 1;  // and another number of frames in flight
      encodeHistograms(d / "d.h5", dict, {}, d / "t2.h5", so, spec, d / "k.h5");
    }
    EXPECT_TRUE(test::sameBytes(d / "t1.h5", d / "t2.h5"));
  }
}

TEST_F(Encoders, KeypointsOfAnotherSequenceOrFramesAreRefusedNamingThem) {
  const auto spec = EncodingSpec::make("bow", {}, "spm");
  EXPECT_EQ(errorOf([&] { encodeHistograms(d / "d.h5", dict, {}, d / "x.h5", {}, spec, ""); }),
            "--pyramid 1x1,2x2,1x3 needs --keypoints (the keypoints artifact of " + (d / "d.h5") + ")");
  // other frames: a keypoints artifact of the first two frames only
  {
    auto k = readKeypoints(d / "k.h5");
    k.frames = k.frames.slice(0, 2);
    k.offsets.resize(3);
    k.xyz.resize(k.offsets.back() * 3);
    k.index.resize(k.offsets.back());
    k.response.resize(k.offsets.back());
    writeKeypoints(d / "k2.h5", k);
    k = readKeypoints(d / "k.h5");
    k.sequence = "other";
    writeKeypoints(d / "k3.h5", k);
    k = readKeypoints(d / "k.h5");  // frame 0 with one keypoint less
    k.xyz.erase(k.xyz.begin(), k.xyz.begin() + 3);
    k.index.erase(k.index.begin());
    k.response.erase(k.response.begin());
    for (std::size_t i = 1; i < k.offsets.size(); ++i) --k.offsets[i];
    writeKeypoints(d / "k4.h5", k);
  }
  EXPECT_NE(errorOf([&] { encodeHistograms(d / "d.h5", dict, {}, d / "x.h5", {}, spec, d / "k2.h5"); })
                .find((d / "k2.h5") + ": has 2 frames, the descriptors 3"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { encodeHistograms(d / "d.h5", dict, {}, d / "x.h5", {}, spec, d / "k3.h5"); })
                .find((d / "k3.h5") + ": is sequence 'other', the descriptors are of 's'"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { encodeHistograms(d / "d.h5", dict, {}, d / "x.h5", {}, spec, d / "k4.h5"); })
                .find((d / "k4.h5") + ": frame 'f0' has "),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(d / "x.h5"));
}

// A vlad + spm model: loadTrainedRun reads the encoding back from the model's
// recipe, and localize's row of each frame is encode's, float for float.
TEST_F(Encoders, LocalizeOfAVladSpmModelGivesEncodesRows) {
  const std::string hp = encode("vs.h5", "vlad", {}, "spm");
  const auto h = readHistograms(hp);
  auto model = trainModel(h, hp, "knn", resolveClassifierParams("knn", {"k=1", "distance=l2"}, std::nullopt), {}, 0);
  writeModel(d / "model.h5", model.info, *model.classifier);
  TrainedRun r = loadTrainedRun(d / "model.h5", d / "dict.h5");
  EXPECT_EQ(r.encoding.toJson(), EncodingSpec::make("vlad", {}, "spm").toJson());
  Localizer loc(std::move(r));
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(frame_paths[i]);
    const Localization l = loc.localize(frame_paths[i]);
    EXPECT_EQ(l.histogram, std::vector<float>(h.histograms.row(i), h.histograms.row(i) + h.histograms.cols));
    EXPECT_EQ(l.descriptors, h.descriptors[i]);
  }
  // a model of other histograms than the dictionary's K gives: refused when loaded
  Dictionary other = dict;
  other.k = 5;
  other.centroids.resize(5 * dict.dim);
  other.cluster_size.resize(5);
  writeDictionary(d / "dict5.h5", other);
  EXPECT_NE(errorOf([&] { loadTrainedRun(d / "model.h5", d / "dict5.h5"); }).find(d / "dict5.h5"), std::string::npos);
}
