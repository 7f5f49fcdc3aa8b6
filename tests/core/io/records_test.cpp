// The typed records of semloc/records.hpp: what they write (byte for byte the
// JSON the stages wrote by hand before), that they read it back, and each
// error of their validation.
#include "semloc/records.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

using namespace semloc;
using semloc::test::errorOf;

namespace {

void expectError(const std::function<void()>& f, const std::string& what) {
  const std::string msg = errorOf(f);
  EXPECT_NE(msg.find("f.h5"), std::string::npos) << "error must name the file: " << msg;
  EXPECT_NE(msg.find(what), std::string::npos) << "expected '" << what << "' in: " << msg;
}

Recipe sampleRecipe() {
  Recipe r;
  r.detector = "harris3d";
  r.detector_params = {{"radius", 0.06}, {"threshold", 1e-4}};
  r.feature = "fpfh";
  r.feature_params = {{"radius", 0.05}, {"backend", "native"}};
  r.normal_params = {{"k", 10}};
  r.camera.fx = 262.5;
  r.camera.width = 320;
  return r;
}

}  // namespace

// ------------------------------------------------------------------ ShardRange

TEST(ShardRange, WritesTheJsonTheStagesWrote) {
  const std::uint64_t b = 3, e = 7, n = 10;
  const Json by_hand = {{"begin", b}, {"end", e}, {"of", n}};
  EXPECT_EQ((ShardRange{3, 7, 10}.toJson().dump()), by_hand.dump());
  EXPECT_EQ((ShardRange{3, 7, 10}.toJson().dump()), R"({"begin":3,"end":7,"of":10})");
}

TEST(ShardRange, RoundTrips) {
  for (const ShardRange r : {ShardRange{0, 0, 0}, ShardRange{0, 5, 5}, ShardRange{2, 4, 9},
                             ShardRange{0, std::uint64_t(1) << 40, std::uint64_t(1) << 41}}) {
    EXPECT_EQ(ShardRange::fromJson(r.toJson(), "f.h5"), r);
    EXPECT_EQ(ShardRange::fromJson(Json::parse(r.toJson().dump()), "f.h5"), r);
  }
}

TEST(ShardRange, RefusesWhatIsNotARange) {
  const auto from = [](const char* text) { return [=] { ShardRange::fromJson(Json::parse(text), "f.h5"); }; };
  expectError(from(R"([1, 2, 3])"), "expected an object");
  expectError(from(R"("0/2")"), "expected an object");
  expectError(from(R"({"begin": 0, "end": 1})"), "missing \"of\"");
  expectError(from(R"({"end": 1, "of": 2})"), "missing \"begin\"");
  expectError(from(R"({"begin": 0, "of": 2})"), "missing \"end\"");
  expectError(from(R"({"begin": 0, "end": 1, "of": 2, "step": 1})"), "unknown key \"step\"");
  expectError(from(R"({"begin": "0", "end": 1, "of": 2})"), "\"begin\" must be a whole number");
  expectError(from(R"({"begin": 0, "end": 1.5, "of": 2})"), "\"end\" must be a whole number");
  expectError(from(R"({"begin": 0, "end": 1, "of": -2})"), "\"of\" must be a whole number");
  expectError(from(R"({"begin": 0, "end": 1, "of": null})"), "\"of\" must be a whole number");
  expectError(from(R"({"begin": 2, "end": 1, "of": 3})"), "begin <= end <= of");
  expectError(from(R"({"begin": 0, "end": 4, "of": 3})"), "begin <= end <= of");
}

// ------------------------------------------------------------------ Recipe

TEST(Recipe, WritesTheJsonTheStagesWrote) {
  const Recipe r = sampleRecipe();
  const Json by_hand = Json{{"detector", r.detector},
                            {"detector_params", r.detector_params},
                            {"feature", r.feature},
                            {"feature_params", Params(r.feature_params).json()},
                            {"normal_params", Params(r.normal_params).json()},
                            {"camera", cameraJson(r.camera)}};
  EXPECT_EQ(r.dump(), by_hand.dump());
  EXPECT_EQ(r.dump(), r.toJson().dump());
  EXPECT_EQ(r.dump().rfind(R"({"camera":{"cx":319.5,"cy":239.5,"fx":262.5,"fy":525.0,"height":480,"width":320},)", 0),
            0u)
      << r.dump();
}

TEST(Recipe, RoundTrips) {
  const Recipe r = sampleRecipe();
  const Recipe back = Recipe::parse(r.dump(), "f.h5");
  EXPECT_EQ(back.detector, r.detector);
  EXPECT_EQ(back.detector_params, r.detector_params);
  EXPECT_EQ(back.feature, r.feature);
  EXPECT_EQ(back.feature_params, r.feature_params);
  EXPECT_EQ(back.normal_params, r.normal_params);
  EXPECT_EQ(back.camera.fx, r.camera.fx);
  EXPECT_EQ(back.camera.fy, r.camera.fy);
  EXPECT_EQ(back.camera.cx, r.camera.cx);
  EXPECT_EQ(back.camera.cy, r.camera.cy);
  EXPECT_EQ(back.camera.width, r.camera.width);
  EXPECT_EQ(back.camera.height, r.camera.height);
  EXPECT_EQ(back.dump(), r.dump()) << "the attribute's bytes survive a round trip";
  // a global feature's recipe: detector "none", no detector parameters
  Recipe g;
  g.detector = "none";
  g.feature = "esf";
  EXPECT_EQ(Recipe::parse(g.dump(), "f.h5").dump(), g.dump());
}

TEST(Recipe, WithoutACameraTakesTheDefault) {
  Json j = sampleRecipe().toJson();
  j.erase("camera");
  const Recipe r = Recipe::fromJson(j, "f.h5");
  EXPECT_EQ(r.camera.fx, Camera{}.fx);
  EXPECT_EQ(r.camera.width, Camera{}.width);
}

TEST(Recipe, RefusesWhatIsNotARecipe) {
  const auto without = [](const char* key) {
    return [=] {
      Json j = sampleRecipe().toJson();
      j.erase(key);
      Recipe::fromJson(j, "f.h5");
    };
  };
  const auto with = [](const char* key, Json v) {
    return [=] {
      Json j = sampleRecipe().toJson();
      j[key] = v;
      Recipe::fromJson(j, "f.h5");
    };
  };
  expectError([] { Recipe::parse("{not json", "f.h5"); }, "recipe is not JSON");
  expectError([] { Recipe::parse("[1]", "f.h5"); }, "recipe is not an object");
  expectError(without("feature"), "recipe has no feature");
  expectError(without("detector"), "recipe has no detector");
  expectError(without("feature_params"), "recipe has no \"feature_params\" object");
  expectError(without("normal_params"), "recipe has no \"normal_params\" object");
  expectError(without("detector_params"), "recipe has no \"detector_params\" object");
  expectError(with("feature", 3), "recipe has no feature");
  expectError(with("detector", Json::array()), "recipe has no detector");
  expectError(with("feature_params", "radius=0.05"), "recipe has no \"feature_params\" object");
  expectError(with("encoding", "bow"), "unknown key \"encoding\"");
  expectError(with("camera", "kinect"), "\"recipe camera\" must be an object");
  expectError(with("camera", Json{{"fx", -1.0}}), "fx and fy must be positive");
  expectError(with("camera", Json{{"fx", 525.0}, {"zoom", 2}}), "unknown key \"zoom\"");
  expectError(with("camera", Json{{"width", 0}}), "width");
}
