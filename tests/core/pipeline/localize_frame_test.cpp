// core/pipeline localize: a live frame goes through the batch stages'
// per-frame steps and their checks (detectFrame, describeFrame, encode's
// dictionary check, encodeFrame). On real Kinect frames, localize's histogram
// of a frame is encode's row for it; a frame the batch path refuses is refused
// by localize with the same message.
#include "semloc/localize.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "semloc/error.hpp"
#include "semloc/normals.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/registry.hpp"
#include "test_support.hpp"

using namespace semloc;
using semloc::test::errorOf;

namespace {

/// A detector whose last keypoint is one past the cloud's points: describe
/// must refuse it (a feature would read beyond the cloud).
class BeyondTheCloud : public Detector {
 public:
  KeypointList detect(const FrameCloud& f) const override {
    KeypointList k;
    k.index = {0, static_cast<std::int64_t>(f.cloud->size())};
    k.xyz = {0, 0, 1, 0, 0, 1};
    k.response = {0, 0};
    return k;
  }
};

/// A detector with one keypoint index but two coordinates and two responses.
class Ragged : public Detector {
 public:
  KeypointList detect(const FrameCloud&) const override {
    KeypointList k;
    k.index = {0};
    k.xyz = {0, 0};
    k.response = {0, 0};
    return k;
  }
};


/// Three real Kinect frames, labelled PO, CR, PO, in a manifest; the batch
/// run of us + fpfh, a K = 4 dictionary, encode and a knn model on the histograms.
class LocalizeFrame : public ::testing::Test {
 protected:
  void SetUp() override {
    frames = test::kinectFrames();
    ASSERT_GE(frames.size(), 3u);
    frames.resize(3);
    std::string list;
    const char* label[] = {"PO", "CR", "PO"};
    for (std::size_t i = 0; i < 3; ++i)
      list += std::string(i ? "," : "") + R"({"id":"f)" + std::to_string(i) + R"(","cloud":")" + frames[i] +
              R"(","label":")" + label[i] + R"("})";
    test::writeText(d / "m.json",
                    R"({"classes":[{"code":"PO"},{"code":"CR"}],"sequences":{"s":[)" + list + "]}}");
    m = loadManifest(d / "m.json");
    test::writeText(d / "one.json", R"({"classes":[{"code":"PO"},{"code":"CR"}],"sequences":{"s":[{"id":"f0","cloud":")" +
                                        frames[0] + R"(","label":"PO"}]}})");
    one = loadManifest(d / "one.json");  // the refusals: one frame, so which one fails first is known
    det = resolveParams(DetectorRegistry::instance().get("us").params, {"radius=0.08"}, "us");
    feat = resolveParams(FeatureRegistry::instance().get("fpfh").params, {}, "fpfh");
    normals = resolveParams(normalParamSpecs(), {}, "normals");
    detectSequence(m, "s", "us", det, {}, d / "k.h5");
    describeKeypoints(d / "k.h5", m.camera, "fpfh", feat, normals, {}, d / "d.h5");
    KMeansOptions o;
    o.k = 4;
    dict = buildDictionary(d / "d.h5", o, {});
    encodeHistograms(d / "d.h5", dict, {}, d / "h.h5");
    h = readHistograms(d / "h.h5");
  }

  /// The trained run of the batch run, as loadTrainedRun would give it, with another detector if asked.
  TrainedRun trainedRun(const std::string& detector = "us") const {
    TrainedRun r;
    r.model_path = d / "model.h5";
    r.dictionary_path = d / "dictionary.h5";
    r.model = trainModel(h, d / "h.h5", "knn", resolveClassifierParams("knn", {"k=1"}, std::nullopt), {}, 0);
    r.dictionary = dict;
    r.detector = detector;
    r.detector_params = detector == "us" ? det : resolveParams({}, {}, detector);
    r.feature = "fpfh";
    r.feature_params = feat;
    r.normal_params = normals;
    r.camera = m.camera;
    return r;
  }

  test::TempDir d{"localize-frame"};
  std::vector<std::string> frames;
  Manifest m, one;
  Params det, feat, normals;
  Dictionary dict;
  HistogramSet h;
};

}  // namespace

SEMLOC_REGISTER(Detector, {"test-beyond-cloud", "test: a keypoint index one past the cloud", {},
                           [](const semloc::Params&) -> std::unique_ptr<semloc::Detector> {
                             return std::make_unique<BeyondTheCloud>();
                           }})
SEMLOC_REGISTER(Detector, {"test-ragged", "test: keypoint arrays of different lengths", {},
                           [](const semloc::Params&) -> std::unique_ptr<semloc::Detector> {
                             return std::make_unique<Ragged>();
                           }})

// localize's histogram of a frame is, float for float, encode's row of that
// frame in the histograms artifact (and so its class is classify's).
TEST_F(LocalizeFrame, HistogramOfAFrameIsEncodesRow) {
  ASSERT_EQ(h.histograms.rows, 3u);
  Localizer loc(trainedRun());
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(frames[i]);
    const Localization l = loc.localize(frames[i]);
    EXPECT_EQ(l.histogram, std::vector<float>(h.histograms.row(i), h.histograms.row(i) + h.histograms.cols));
    EXPECT_EQ(l.descriptors, h.descriptors[i]);
    EXPECT_GT(l.descriptors, 0u);
  }
}

// describe refuses keypoints beyond their cloud; localize used to hand them to
// the feature (which indexes the cloud with them): now the same refusal.
TEST_F(LocalizeFrame, AKeypointBeyondTheCloudIsRefusedAsDescribeRefusesIt) {
  detectSequence(one, "s", "test-beyond-cloud", {}, {}, d / "kbad.h5");  // detect knows no cloud size
  const std::string batch =
      errorOf([&] { describeKeypoints(d / "kbad.h5", m.camera, "fpfh", feat, normals, {}, d / "dbad.h5"); });
  const std::string what = ": keypoint index beyond the cloud: the keypoints of ";
  EXPECT_EQ(batch, frames[0] + what + (d / "kbad.h5") + " do not belong to this cloud");
  Localizer loc(trainedRun("test-beyond-cloud"));
  EXPECT_EQ(errorOf([&] { loc.localize(frames[0]); }),
            frames[0] + what + "detector test-beyond-cloud do not belong to this cloud");
}

// detect refuses a detector's inconsistent keypoint arrays; localize did not check them.
TEST_F(LocalizeFrame, InconsistentKeypointArraysAreRefusedAsDetectRefusesThem) {
  const std::string batch = errorOf([&] { detectSequence(one, "s", "test-ragged", {}, {}, d / "kr.h5"); });
  EXPECT_EQ(batch, frames[0] + ": detector test-ragged returned inconsistent keypoint arrays");
  Localizer loc(trainedRun("test-ragged"));
  EXPECT_EQ(errorOf([&] { loc.localize(frames[0]); }), batch);
}

// encode refuses a dictionary of another dimension before reading a frame;
// localize did not check it (encodeFrame would read dim floats per
// descriptor): now the same refusal when the run is loaded.
TEST_F(LocalizeFrame, ADictionaryOfAnotherDimensionIsRefusedAsEncodeRefusesIt) {
  Dictionary small = dict;
  small.dim = 5;
  small.centroids.assign(small.k * small.dim, 0.f);
  EXPECT_EQ(errorOf([&] { encodeHistograms(d / "d.h5", small, {}, d / "h5.h5"); }),
            (d / "d.h5") + ": holds fpfh descriptors of dimension 33 but the dictionary is of fpfh, dimension 5");
  TrainedRun r = trainedRun();
  r.dictionary = small;
  EXPECT_EQ(errorOf([&] { Localizer loc(std::move(r)); }),
            (d / "model.h5") + ": holds fpfh descriptors of dimension 33 but the dictionary " + (d / "dictionary.h5") +
                " is of fpfh, dimension 5");
}
