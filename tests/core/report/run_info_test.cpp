// RunInfo, the run record of score's report.json: round trip, and every validation error.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/run_info.hpp"
#include "test_support.hpp"

using semloc::Json;
using semloc::RunInfo;

namespace {

// what pipelines/stages.mk passes to score --run-info
const char* kPipelineRecord =
    R"({"detector":"harris3d","feature":"shot","k":50,"classifier":"svm","smooth":"hmm","train":"train","test":"test"})";

std::string errorOf(const Json& j, const std::string& where = "--run-info") {
  return semloc::test::errorOf([&] { RunInfo::fromJson(j, where); });
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(RunInfo, ReadsThePipelineRecord) {
  const RunInfo r = RunInfo::fromJson(Json::parse(kPipelineRecord), "--run-info");
  EXPECT_EQ(r.detector, "harris3d");
  EXPECT_EQ(r.feature, "shot");
  EXPECT_EQ(r.k, 50);
  EXPECT_EQ(r.classifier, "svm");
  EXPECT_EQ(r.smooth, "hmm");
  EXPECT_EQ(r.smoothing(), "hmm");
  EXPECT_EQ(r.train, "train");
  EXPECT_EQ(r.test, "test");
}

TEST(RunInfo, RoundTripIsByteIdentical) {
  // score writes the record with dump(2) inside report.json: the same value, the same bytes
  for (const char* text :
       {kPipelineRecord, R"({"classifier":"svm","detector":"none","feature":"esf","k":0})",
        R"({"detector":"us","feature":"fpfh","k":25,"classifier":"knn","smooth":"none","train":"a","test":"b"})"}) {
    const Json j = Json::parse(text);
    const RunInfo r = RunInfo::fromJson(j, "x");
    EXPECT_EQ(r.toJson(), j) << text;
    EXPECT_EQ(r.toJson().dump(2), j.dump(2)) << text;
    EXPECT_EQ(RunInfo::fromJson(r.toJson(), "x"), r) << text;
  }
}

TEST(RunInfo, OptionalFieldsStayAbsent) {
  const RunInfo r =
      RunInfo::fromJson(Json::parse(R"({"detector":"narf","feature":"narf","k":25,"classifier":"svm"})"), "x");
  EXPECT_FALSE(r.smooth);
  EXPECT_FALSE(r.train);
  EXPECT_FALSE(r.test);
  EXPECT_EQ(r.smoothing(), "none");
  EXPECT_EQ(r.toJson().size(), 4u);
  EXPECT_FALSE(r.toJson().contains("smooth"));
}

TEST(RunInfo, RefusesWhatIsNotAnObject) {
  for (const char* text : {"[1,2]", "null", "\"svm\"", "3"}) {
    const std::string e = errorOf(Json::parse(text));
    EXPECT_TRUE(has(e, "--run-info: ")) << e;
    EXPECT_TRUE(has(e, "must be a JSON object")) << e;
  }
}

TEST(RunInfo, RefusesAMissingRequiredKey) {
  for (const char* key : {"detector", "feature", "k", "classifier"}) {
    Json j = Json::parse(kPipelineRecord);
    j.erase(key);
    const std::string e = errorOf(j, "r.json: \"run\"");
    EXPECT_TRUE(has(e, "r.json: \"run\": ")) << e;
    EXPECT_TRUE(has(e, std::string("no \"") + key + "\"")) << e;
  }
}

TEST(RunInfo, RefusesAWrongType) {
  const std::vector<std::pair<const char*, Json>> cases = {
      {"detector", nullptr}, {"feature", 3},        {"classifier", Json::array()}, {"smooth", true},
      {"train", 1.5},        {"test", nullptr},     {"k", "50"},                   {"k", 50.5},
      {"k", nullptr},        {"k", Json::object()}};
  for (const auto& [key, value] : cases) {
    Json j = Json::parse(kPipelineRecord);
    j[key] = value;
    const std::string e = errorOf(j);
    EXPECT_TRUE(has(e, std::string("\"") + key + "\" must be " + (std::string(key) == "k" ? "an integer" : "a string")))
        << key << " = " << value.dump() << ": " << e;
    EXPECT_TRUE(has(e, value.dump())) << e;  // says what it got
  }
}

TEST(RunInfo, RefusesANegativeOrHugeK) {
  Json j = Json::parse(kPipelineRecord);
  j["k"] = -1;
  EXPECT_TRUE(has(errorOf(j), "\"k\" must be >= 0")) << errorOf(j);
  j["k"] = 18446744073709551615ull;
  EXPECT_TRUE(has(errorOf(j), "\"k\" is too large")) << errorOf(j);
}

TEST(RunInfo, RefusesUnknownKeys) {
  Json j = Json::parse(kPipelineRecord);
  j["dataset"] = "demo";
  const std::string e = errorOf(j);
  EXPECT_TRUE(has(e, "--run-info: unknown key \"dataset\"")) << e;
  // and lists the keys it knows
  EXPECT_TRUE(has(e, "detector, feature, k, encoding, pyramid, classifier, smooth, train, test")) << e;
}

// issue 21: the encoding of the histograms and the spatial pyramid complete the cell
const char* kEncodedRecord =
    R"({"detector":"us","feature":"pfhrgb+shotcolor","k":100,"encoding":"vlad","pyramid":"spm+depth",)"
    R"("classifier":"svm","train":"train","test":"test"})";

TEST(RunInfo, ReadsEncodingAndPyramid) {
  const RunInfo r = RunInfo::fromJson(Json::parse(kEncodedRecord), "--run-info");
  EXPECT_EQ(r.feature, "pfhrgb+shotcolor");
  EXPECT_EQ(r.encoding, "vlad");
  EXPECT_EQ(r.pyramid, "spm+depth");
  EXPECT_EQ(r.encodingName(), "vlad");
  EXPECT_EQ(r.pyramidName(), "spm+depth");
  EXPECT_FALSE(r.smooth);
}

TEST(RunInfo, EncodingAndPyramidRoundTripWithAndWithoutThem) {
  for (const char* text : {kEncodedRecord, kPipelineRecord,
                           R"({"detector":"us","feature":"fpfh","k":25,"classifier":"svm","encoding":"bow"})",
                           R"({"detector":"us","feature":"fpfh","k":25,"classifier":"svm","pyramid":"spm"})"}) {
    const Json j = Json::parse(text);
    const RunInfo r = RunInfo::fromJson(j, "x");
    EXPECT_EQ(r.toJson(), j) << text;
    EXPECT_EQ(r.toJson().dump(2), j.dump(2)) << text;
    EXPECT_EQ(RunInfo::fromJson(r.toJson(), "x"), r) << text;
  }
  // a report written before the keys existed: bow, no pyramid, and written back without them
  const RunInfo old = RunInfo::fromJson(Json::parse(kPipelineRecord), "x");
  EXPECT_FALSE(old.encoding);
  EXPECT_FALSE(old.pyramid);
  EXPECT_EQ(old.encodingName(), "bow");
  EXPECT_EQ(old.pyramidName(), "none");
  EXPECT_FALSE(old.toJson().contains("encoding"));
  EXPECT_FALSE(old.toJson().contains("pyramid"));
  EXPECT_EQ(old.toJson().dump(), Json::parse(kPipelineRecord).dump());
  // "encoding": "bow" given is kept (the same cell as absent, but the record is what score was given)
  const RunInfo given = RunInfo::fromJson(Json::parse(R"({"detector":"us","feature":"fpfh","k":25,"classifier":"svm","encoding":"bow"})"), "x");
  EXPECT_EQ(given.encoding, "bow");
  EXPECT_NE(given, RunInfo::fromJson(Json::parse(R"({"detector":"us","feature":"fpfh","k":25,"classifier":"svm"})"), "x"));
}

TEST(RunInfo, RefusesAWrongTypeOfEncodingOrPyramid) {
  for (const char* key : {"encoding", "pyramid"})
    for (const Json& value : {Json(nullptr), Json(3), Json::array({"vlad"}), Json(true)}) {
      Json j = Json::parse(kEncodedRecord);
      j[key] = value;
      const std::string e = errorOf(j, "r.json: \"run\"");
      EXPECT_TRUE(has(e, std::string("r.json: \"run\": \"") + key + "\" must be a string, got " + value.dump()))
          << key << " = " << value.dump() << ": " << e;
    }
}
