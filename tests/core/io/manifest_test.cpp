#include "semloc/manifest.hpp"

#include <gtest/gtest.h>

#include "semloc/error.hpp"
#include "test_support.hpp"

using namespace semloc;
using semloc::test::TempDir;
using semloc::test::writeText;

namespace {

std::string good() {
  return R"({"semloc_manifest": 1, "name": "t",
    "classes": [{"code": "CR", "name": "Corridor"}, {"code": "TO", "name": "Toilet"}],
    "camera": {"fx": 262.5, "fy": 262.5, "cx": 159.5, "cy": 119.5, "width": 320, "height": 240},
    "sequences": {
      "train": [{"id": "a", "cloud": "clouds/a.pcd", "label": "CR"}, {"id": "b", "cloud": "/abs/b.pcd", "label": "TO"}],
      "test": [{"id": "c", "cloud": "c.pcd"}]}})";
}

std::string errorOf(const std::string& text) {
  TempDir d("manifest");
  writeText(d / "m.json", text);
  try {
    loadManifest(d / "m.json");
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find(d / "m.json"), std::string::npos) << "error must name the file: " << msg;
    return msg;
  }
  ADD_FAILURE() << "no error for: " << text;
  return "";
}

}  // namespace

TEST(Manifest, ParsesClassesSequencesCameraAndResolvesPaths) {
  TempDir d("manifest");
  writeText(d / "m.json", good());
  auto m = loadManifest(d / "m.json");
  EXPECT_EQ(m.name, "t");
  ASSERT_EQ(m.classes.size(), 2u);
  EXPECT_EQ(m.classes.code[1], "TO");
  EXPECT_EQ(m.classes.name[0], "Corridor");
  EXPECT_DOUBLE_EQ(m.camera.fx, 262.5);
  EXPECT_EQ(m.camera.width, 320);
  const auto& train = m.sequence("train");
  ASSERT_EQ(train.size(), 2u);
  EXPECT_EQ(train[0].cloud, d / "clouds/a.pcd");
  EXPECT_EQ(train[1].cloud, "/abs/b.pcd");
  auto t = m.frameTable("train");
  EXPECT_EQ(t.label, (std::vector<std::int32_t>{0, 1}));
  EXPECT_EQ(m.frameTable("test").label, (std::vector<std::int32_t>{-1}));
}

TEST(Manifest, ErrorsNameTheFileAndTheProblem) {
  EXPECT_NE(errorOf("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(errorOf(R"({"sequences": {"s": [{"id": "a", "cloud": "a.pcd"}]}})").find("missing \"classes\""),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"classes": [{"code": "CR"}, {"code": "CR"}], "sequences": {"s": [{"id": "a", "cloud": "a"}]}})")
                .find("duplicate class code"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"classes": [{"code": "CR"}], "sequences": {"s": [{"id": "a", "cloud": "a", "label": "XX"}]}})")
                .find("label 'XX' is not in"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"classes": [{"code": "CR"}], "sequences": {"s": [{"id": "a", "cloud": "a"}, {"id": "a", "cloud": "b"}]}})")
                .find("duplicate frame id"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"classes": [{"code": "CR"}], "sequences": {"s": [{"id": "a"}]}})").find("sequences.s[0]"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"classes": [{"code": "CR"}], "sequences": {}})").find("non-empty"), std::string::npos);
}

TEST(Manifest, UnknownSequenceListsKnownOnes) {
  TempDir d("manifest");
  writeText(d / "m.json", good());
  auto m = loadManifest(d / "m.json");
  try {
    m.sequence("nope");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("test, train"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadManifest(d / "missing.json"), Error);
}

TEST(Manifest, FromFolderAndCsv) {
  TempDir d("manifest");
  semloc::test::fs::create_directories(d / "clouds");
  writeText(d / "clouds/f1.pcd", "x");
  writeText(d / "clouds/f2.pcd", "x");
  writeText(d / "labels.csv", "frame,label\nf1,CR\nf2.pcd,TO\n");
  ManifestFromFolderOptions o;
  o.folder = d / "clouds";
  o.csv = d / "labels.csv";
  o.sequence = "seq1";
  writeText(d / "m.json", manifestFromFolder(o, d.path().string()));
  auto m = loadManifest(d / "m.json");
  ASSERT_EQ(m.sequence("seq1").size(), 2u);
  EXPECT_EQ(m.sequence("seq1")[1].label, "TO");
  EXPECT_EQ(m.sequence("seq1")[0].cloud, d / "clouds/f1.pcd");
  EXPECT_EQ(m.classes.size(), 10u);

  writeText(d / "bad.csv", "f1,CR\nf3,CR\n");
  o.csv = d / "bad.csv";
  try {
    manifestFromFolder(o, d.path().string());
    FAIL();
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("bad.csv: line 2"), std::string::npos) << msg;
  }
}
