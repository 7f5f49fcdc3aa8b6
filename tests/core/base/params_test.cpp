#include "semloc/params.hpp"

#include <gtest/gtest.h>

#include "semloc/error.hpp"

using namespace semloc;

TEST(Params, DefaultsOverridesAndTypes) {
  ParamSpecs specs = {{"radius", 0.05, "r"}, {"k", 7, "k"}, {"on", true, "b"}, {"mode", "a", "m"},
                      {"grid", Json::array({1.0, 10.0}), "g"}};
  auto p = resolveParams(specs, {"radius=0.1", "on=false", "grid=0.5,2,8"}, "feature x");
  EXPECT_DOUBLE_EQ(p.num("radius"), 0.1);
  EXPECT_EQ(p.integer("k"), 7);
  EXPECT_FALSE(p.flag("on"));
  EXPECT_EQ(p.str("mode"), "a");
  EXPECT_EQ(p.json()["grid"], Json::array({0.5, 2.0, 8.0}));
}

TEST(Params, RejectsUnknownMalformedAndDuplicates) {
  ParamSpecs specs = {{"radius", 0.05, "r"}, {"k", 7, "k"}};
  EXPECT_THROW(resolveParams(specs, {"nope=1"}, "feature x"), Error);
  EXPECT_THROW(resolveParams(specs, {"radius"}, "feature x"), Error);
  EXPECT_THROW(resolveParams(specs, {"radius=abc"}, "feature x"), Error);
  EXPECT_THROW(resolveParams(specs, {"k=1.5"}, "feature x"), Error);
  EXPECT_THROW(resolveParams(specs, {"k=1", "k=2"}, "feature x"), Error);
  try {
    resolveParams(specs, {"nope=1"}, "feature x");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("feature x: unknown parameter 'nope' (known: radius, k)"), std::string::npos)
        << e.what();
  }
}

TEST(Params, RejectsNonFiniteAndBelowMinimum) {
  ParamSpecs specs = {{"voxel", 0.01, "v", 0.0}, {"n", 5, "n", 0}, {"free", 1.0, "f"}};
  EXPECT_THROW(resolveParams(specs, {"voxel=nan"}, "feature x"), Error);
  EXPECT_THROW(resolveParams(specs, {"free=inf"}, "feature x"), Error);
  EXPECT_THROW(resolveParams(specs, {"voxel=-0.01"}, "feature x"), Error);
  EXPECT_THROW(resolveParams(specs, {"n=-1"}, "feature x"), Error);
  EXPECT_DOUBLE_EQ(resolveParams(specs, {"voxel=0"}, "feature x").num("voxel"), 0.0);
  EXPECT_DOUBLE_EQ(resolveParams(specs, {"free=-3"}, "feature x").num("free"), -3.0);
  EXPECT_NE(describeParams(specs).find("(>= 0.0)"), std::string::npos) << describeParams(specs);
}
