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

// ---- ambiguous manifests: duplicate keys, clouds listed twice, unknown keys

namespace {
// good() with one replacement
std::string goodWith(const std::string& from, const std::string& to) {
  std::string s = good();
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}
#define EXPECT_HAS(s, what) EXPECT_NE((s).find(what), std::string::npos) << (s)
}  // namespace

TEST(Manifest, DuplicateKeysAtAnyDepthAreErrors) {
  EXPECT_HAS(errorOf(goodWith(R"("name": "t",)", R"("name": "t", "name": "u",)")),
             "m.json: duplicate key \"name\" at the top level");
  EXPECT_HAS(errorOf(goodWith(R"("test": [)", R"("train": [{"id": "z", "cloud": "z.pcd"}], "test": [)")),
             "m.json: duplicate key \"train\" in \"sequences\"");
  EXPECT_HAS(errorOf(goodWith(R"("cloud": "/abs/b.pcd",)", R"("cloud": "/abs/b.pcd", "cloud": "/abs/x.pcd",)")),
             "m.json: duplicate key \"cloud\" in \"sequences.train[1]\"");
  EXPECT_HAS(errorOf(goodWith(R"("fx": 262.5,)", R"("fx": 262.5, "fx": 100,)")), "duplicate key \"fx\" in \"camera\"");
  EXPECT_HAS(errorOf(goodWith(R"({"code": "TO", "name": "Toilet"})", R"({"code": "TO", "code": "CR"})")),
             "duplicate key \"code\" in \"classes[1]\"");
  // the same key in different objects is fine
  EXPECT_NO_THROW(parseManifest(good(), "/d/m.json"));
}

TEST(Manifest, SameCloudTwiceInOneSequenceIsAnError) {
  EXPECT_HAS(errorOf(goodWith(R"("cloud": "/abs/b.pcd")", R"("cloud": "./clouds/x/../a.pcd")")),
             "m.json: sequences.train[1]: cloud './clouds/x/../a.pcd' is already listed by sequences.train[0] ('a')");
  // in two sequences it is not (a frame may be in a training and a test list)
  EXPECT_NO_THROW(parseManifest(goodWith(R"("cloud": "c.pcd")", R"("cloud": "clouds/a.pcd")"), "/d/m.json"));
}

TEST(Manifest, UnknownKeysAreErrorsListingTheKnownOnes) {
  EXPECT_HAS(errorOf(goodWith(R"("sequences":)", R"("sequnces": {}, "sequences":)")),
             "m.json: manifest: unknown key \"sequnces\" (known keys: semloc_manifest, name, classes, camera, depth_encoding, objects, sequences)");
  EXPECT_HAS(errorOf(goodWith(R"("label": "TO")", R"("lable": "TO")")),
             "m.json: sequences.train[1]: unknown key \"lable\" (known keys: id, cloud, depth, color, mat, index, label, timestamp, camera, objects)");
}

TEST(Manifest, FrameTimestampIsAnOptionalNumber) {
  const Manifest m = parseManifest(goodWith(R"("label": "TO")", R"("label": "TO", "timestamp": 1355495175.814)"),
                                   "/d/m.json");
  ASSERT_TRUE(m.sequence("train")[1].timestamp.has_value());
  EXPECT_DOUBLE_EQ(*m.sequence("train")[1].timestamp, 1355495175.814);
  EXPECT_FALSE(m.sequence("train")[0].timestamp.has_value());
  EXPECT_HAS(errorOf(goodWith(R"("label": "TO")", R"("label": "TO", "timestamp": "noon")")),
             "sequences.train[1]: \"timestamp\" must be a number");
}

TEST(Manifest, NameAndCameraTypesAreChecked) {
  EXPECT_HAS(errorOf(goodWith(R"("name": "t")", R"("name": 7)")), "\"name\" must be a non-empty string");
  EXPECT_HAS(errorOf(goodWith(R"("width": 320)", R"("width": 1e300)")), "camera: \"width\" must be a whole number");
  EXPECT_HAS(errorOf(goodWith(R"("width": 320)", R"("width": 0)")), "camera: fx, fy, width and height must be positive");
  EXPECT_HAS(errorOf(goodWith(R"("fx": 262.5)", R"("fx": "big")")), "camera: \"fx\" must be a number");
  EXPECT_EQ(parseManifest(goodWith(R"("width": 320)", R"("width": 320.0)"), "/d/m.json").camera.width, 320);
}

TEST(Manifest, ParseManifestIsLoadManifestWithoutTheFile) {
  TempDir d("manifest");
  writeText(d / "m.json", good());
  const Manifest a = loadManifest(d / "m.json"), b = parseManifest(good(), d / "m.json");
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.sequence("train")[0].cloud, b.sequence("train")[0].cloud);
  EXPECT_EQ(a.classes.code, b.classes.code);
}

// ---- the CSV readers of semloc-manifest, pure functions over text

TEST(ManifestCsv, LabelsCsv) {
  const auto rows = parseLabelsCsv("frame,label\r\n f1 ,\"CR\"\r\n# c\n\nf2.pcd,TO", "l.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].frame, "f1");
  EXPECT_EQ(rows[0].label, "CR");
  EXPECT_EQ(rows[0].line, 2);
  EXPECT_EQ(rows[1].frame, "f2.pcd");
  EXPECT_EQ(rows[1].line, 5);
  auto err = [](const std::string& text) {
    try {
      parseLabelsCsv(text, "l.csv");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(err("f1 CR\n"), "l.csv: line 1: expected frame,label");
  EXPECT_EQ(err("f1,CR\n,TO\n"), "l.csv: line 2: empty frame name");
  EXPECT_EQ(err("f1,\n"), "l.csv: line 1: empty label");
  EXPECT_EQ(err("frame,label\n# nothing\n"), "l.csv: no frames listed");
}

TEST(ManifestCsv, ClassesCsv) {
  const auto c = parseClassesCsv("code,name\nCR,Corridor\n  \n# x\nHA,\"Hall\"\nXX\n", "c.csv");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[1], (std::pair<std::string, std::string>{"HA", "Hall"}));
  EXPECT_EQ(c[2], (std::pair<std::string, std::string>{"XX", "XX"}));
  EXPECT_THROW(parseClassesCsv("CR,a\nCR,b\n", "c.csv"), Error);
  EXPECT_THROW(parseClassesCsv(",a\n", "c.csv"), Error);
  EXPECT_THROW(parseClassesCsv("code,name\n", "c.csv"), Error);
}

TEST(ManifestCsv, UnknownLabelsWithoutClassesGetTheHint) {
  TempDir d("manifest");
  semloc::test::fs::create_directories(d / "clouds");
  writeText(d / "clouds/f1.pcd", "x");
  writeText(d / "clouds/f2.pcd", "x");
  writeText(d / "labels.csv", "f1,corridor\nf2,office\n");
  ManifestFromFolderOptions o;
  o.folder = d / "clouds";
  o.csv = d / "labels.csv";
  try {
    manifestFromFolder(o, d.path().string());
    FAIL();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_HAS(msg, "labels.csv: line 1: label 'corridor' is not a known class code (without --classes the classes are "
                    "ViDRILO's ten: CR, HA, PO, SO, TR, TO, SE, VC, WH, EA; give --classes FILE with \"code,name\" "
                    "lines for your own; labels in this CSV that are not codes: 'corridor', 'office')");
  }
  o.classes = {{"corridor", "Corridor"}};
  try {
    manifestFromFolder(o, d.path().string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_HAS(std::string(e.what()), "line 2: label 'office' is not a known class code (classes: corridor; labels in this CSV that are not among them: 'office')");
  }
}

TEST(Manifest, DeepNestingIsRefusedEarly) {
  EXPECT_HAS(errorOf(std::string(100000, '[') + std::string(100000, ']')), "nested deeper than 32 levels");
}
