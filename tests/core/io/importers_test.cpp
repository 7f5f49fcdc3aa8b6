// core/io importers: each dataset layout -> a manifest, on small layouts
// written here (the .mat files with libmatio, v5 and v7.3), and what each
// refuses, naming the file and the field.
#include <gtest/gtest.h>
#include <matio.h>

#include <filesystem>

#include "semloc/error.hpp"
#include "semloc/importers.hpp"
#include "semloc/manifest.hpp"
#include "semloc/matwrite.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

using semloc::Json;
using semloc::test::TempDir;
using semloc::test::writeText;

using semloc::test::errorOf;

/// A 2 x 2 16-bit PGM (any bytes: the importers do not decode images).
void touchImage(const std::string& p) {
  fs::create_directories(fs::path(p).parent_path());
  writeText(p, std::string("P5 2 2 65535\n") + std::string(8, '\x01'));
}

/// Validate an importer's manifest as the stages will read it.
semloc::Manifest load(const Json& j, const TempDir& d) {
  return semloc::parseManifest(j.dump(), d / "manifest.json");
}

// ------------------------------------------------------------------ TUM
TEST(Tum, ListsParseAndPairByNearestTimestamp) {
  const auto rgb = semloc::parseTumList("# color images\n3.00 rgb/3.png\n1.00 rgb/1.png\n\n2.00 rgb/2.png\r\n", "rgb.txt");
  ASSERT_EQ(rgb.size(), 3u);
  EXPECT_EQ(rgb[0].stamp, "3.00");
  EXPECT_EQ(rgb[1].line, 3);
  const auto depth = semloc::parseTumList("2.012 d/2.png\n0.995 d/1.png\n2.019 d/2b.png\n9.0 d/9.png\n", "depth.txt");
  const auto pairs = semloc::associateTum(rgb, depth, 0.02);
  // colour 3.00 has no depth within 20 ms; 2.00 takes the nearer 2.012; 1.00 takes 0.995; 2.019 and 9.0 stay alone
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(rgb[pairs[0].first].stamp, "1.00");
  EXPECT_EQ(depth[pairs[0].second].stamp, "0.995");
  EXPECT_EQ(rgb[pairs[1].first].stamp, "2.00");
  EXPECT_EQ(depth[pairs[1].second].stamp, "2.012");

  EXPECT_NE(errorOf([] { semloc::parseTumList("1.0 a.png\n1.0 b.png\n", "rgb.txt"); })
                .find("rgb.txt: line 2: timestamp 1.0 is listed twice (line 1)"),
            std::string::npos);
  EXPECT_NE(errorOf([] { semloc::parseTumList("1e3 a.png\n", "rgb.txt"); }).find("line 1: timestamp '1e3' is not a plain decimal"),
            std::string::npos);
  EXPECT_NE(errorOf([] { semloc::parseTumList("1.0\n", "rgb.txt"); }).find("line 1: expected 'timestamp file'"),
            std::string::npos);
  EXPECT_NE(errorOf([] { semloc::parseTumList("1.0 ../../etc/x.png\n", "rgb.txt"); }).find("leaves the sequence's folder"),
            std::string::npos);
  EXPECT_NE(errorOf([] { semloc::parseTumList("# nothing\n", "rgb.txt"); }).find("lists no images"), std::string::npos);
}

TEST(Tum, ShuffledAndMissingTimestampsGiveTimeOrderedFramesWithTimestamps) {
  TempDir d("import-tum");
  const fs::path seq = d.path() / "fr1";
  fs::create_directories(seq);
  // shuffled lines; colour 4.0 has no depth partner, depth 7.5 no colour partner
  writeText(seq / "rgb.txt", "# timestamp filename\n2.000000 rgb/2.png\n4.000000 rgb/4.png\n1.000000 rgb/1.png\n3.000000 rgb/3.png\n");
  writeText(seq / "depth.txt", "3.004000 depth/3.png\n7.500000 depth/7.png\n1.003000 depth/1.png\n2.010000 depth/2.png\n");
  for (const char* f : {"rgb/1.png", "rgb/2.png", "rgb/3.png", "rgb/4.png", "depth/1.png", "depth/2.png", "depth/3.png", "depth/7.png"})
    touchImage(seq / f);
  writeText(d / "labels.csv", "frame,label\n1.000000,office\n2.000000,office\n3.000000,kitchen\n4.000000,kitchen\n");
  semloc::ImportOptions o;
  o.manifest_dir = d.path();
  o.sequence = "walk";
  const auto r = semloc::importTum(seq, "", d / "labels.csv", 0.02, o);
  const auto m = load(r.manifest, d);
  const auto& f = m.sequence("walk");
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].id, "1.000000");
  EXPECT_EQ(f[2].id, "3.000000");
  ASSERT_TRUE(f[1].timestamp);
  EXPECT_DOUBLE_EQ(*f[1].timestamp, 2.0);
  EXPECT_EQ(f[2].label, "kitchen");
  EXPECT_EQ(m.classes.code, (std::vector<std::string>{"kitchen", "office"}));
  const auto src = semloc::parseSourceSpec(f[1].cloud);
  EXPECT_EQ(fs::path(src.depth).filename(), "2.png");
  EXPECT_NE(src.depth.find("depth"), std::string::npos);
  EXPECT_EQ(src.encoding.depth_scale, 5000);
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("3 pairs; left out 1 colour and 1 depth"), std::string::npos) << r.notes[0];
  // the timestamps reach the frame table every artifact carries
  EXPECT_EQ(m.frameTable("walk").timestamp, (std::vector<double>{1.0, 2.0, 3.0}));

  // a duplicate timestamp in the list is refused, naming the file and both lines
  writeText(seq / "rgb.txt", "1.000000 rgb/1.png\n2.000000 rgb/2.png\n1.000000 rgb/3.png\n");
  EXPECT_NE(errorOf([&] { semloc::importTum(seq, "office", "", 0.02, o); })
                .find((seq / "rgb.txt").string() + ": line 3: timestamp 1.000000 is listed twice (line 1)"),
            std::string::npos);
  // a frame without a label names the labels file and the frame
  writeText(seq / "rgb.txt", "1.000000 rgb/1.png\n2.000000 rgb/2.png\n");
  writeText(d / "few.csv", "1.000000,office\n");
  EXPECT_NE(errorOf([&] { semloc::importTum(seq, "", d / "few.csv", 0.02, o); }).find("has no label for frame '2.000000'"),
            std::string::npos);
  // a label outside --classes is refused, or its frames left out
  o.classes = {{"office", "Office"}};
  writeText(d / "two.csv", "1.000000,office\n2.000000,kitchen\n");
  EXPECT_NE(errorOf([&] { semloc::importTum(seq, "", d / "two.csv", 0.02, o); }).find("classes 'kitchen' of the dataset"),
            std::string::npos);
  o.skip_unlisted = true;
  const auto kept = load(semloc::importTum(seq, "", d / "two.csv", 0.02, o).manifest, d);
  EXPECT_EQ(kept.sequence("walk").size(), 1u);
  EXPECT_EQ(kept.classes.name, std::vector<std::string>{"Office"});
}

// ------------------------------------------------------------------ SUN RGB-D
TEST(Sun, FoldersIntrinsicsAndScenes) {
  TempDir d("import-sun");
  const auto frame = [&](const std::string& rel, const std::string& scene, const std::string& k) {
    const fs::path f = d.path() / "kv1" / rel;
    touchImage(f / "image" / "x.jpg");
    touchImage(f / "depth" / "x.png");
    writeText(f / "scene.txt", scene);
    writeText(f / "intrinsics.txt", k);
  };
  frame("b/0002", "office\n", "520 0 320.5\n0 521 240.5\n0 0 1\n");
  frame("a/0001", "kitchen", "518.857901 0.000000 325.582449\n0.000000 519.469611 253.736166\n0.000000 0.000000 1.000000\n");
  semloc::ImportOptions o;
  o.manifest_dir = d.path();
  const auto m = load(semloc::importSun(d / "kv1", o).manifest, d);
  const auto& f = m.sequence("default");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].id, "a/0001");
  EXPECT_EQ(f[0].label, "kitchen");
  EXPECT_EQ(f[1].label, "office");
  const auto s = semloc::parseSourceSpec(f[1].cloud);
  EXPECT_DOUBLE_EQ(s.camera.fx, 520);
  EXPECT_DOUBLE_EQ(s.camera.cx, 319.5) << "the toolbox's 1-based K made 0-based";
  EXPECT_DOUBLE_EQ(s.camera.cy, 239.5);
  EXPECT_EQ(s.camera.width, 2);
  EXPECT_EQ(s.encoding.kind, "sun");

  EXPECT_NE(errorOf([] { semloc::parseSunIntrinsics("1 0 2\n0 1 2\n0 0", "k.txt"); }).find("k.txt: has 8 numbers, expected 9"),
            std::string::npos);
  EXPECT_NE(errorOf([] { semloc::parseSunIntrinsics("1 0 2 0 1 2 0 0 x", "k.txt"); }).find("'x' is not a number"),
            std::string::npos);
  EXPECT_NE(errorOf([] { semloc::parseSunIntrinsics("1 0 2 0 1 2 0 1 1", "k.txt"); }).find("not a pinhole K"),
            std::string::npos);
  touchImage(d / "kv1/a/0001/depth/y.png");
  EXPECT_NE(errorOf([&] { semloc::importSun(d / "kv1", o); }).find("has 2 images, expected one"), std::string::npos);
}

// ------------------------------------------------------------------ .mat writers
using semloc::mat::cellOfStrings;

/// The ImageCLEF 2014 Configuration struct, as the challenge's .mat holds it.
void writeClefMat(const std::string& file, mat_ft version, std::vector<std::uint8_t> cls, std::size_t obj_rows = 8) {
  mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, version);
  ASSERT_NE(mat, nullptr);
  const char* top[] = {"trainingInfo", "testInfo", "labelClasses", "labelObjects"};
  std::size_t one[2] = {1, 1};
  matvar_t* conf = Mat_VarCreateStruct("Configuration", 2, one, top, 4);
  for (int part = 0; part < 2; ++part) {
    const std::size_t n = cls.size();
    std::vector<std::string> dp, vp;
    std::vector<std::uint8_t> obj(obj_rows * n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const std::string p = part ? "test" : "training";
      dp.push_back(p + "Depth/depth_" + std::to_string(i + 1) + ".pcd");
      vp.push_back("visual_" + std::to_string(i + 1) + ".png");  // a bare name, found in <part>Visual/
      if (obj_rows == 8) obj[1 + 8 * i] = 1;                       // a chair in every frame
      if (obj_rows == 8 && i == 0) obj[7] = 1;                     // and a fridge in the first
    }
    const char* f[] = {"visualPath", "depthPath", "class", "objectAppearance"};
    matvar_t* info = Mat_VarCreateStruct(nullptr, 2, one, f, 4);
    Mat_VarSetStructFieldByName(info, "visualPath", 0, cellOfStrings(nullptr, vp, false));
    Mat_VarSetStructFieldByName(info, "depthPath", 0, cellOfStrings(nullptr, dp, false));
    std::size_t cd[2] = {1, n}, od[2] = {obj_rows, n};
    Mat_VarSetStructFieldByName(info, "class", 0, Mat_VarCreate(nullptr, MAT_C_UINT8, MAT_T_UINT8, 2, cd, cls.data(), 0));
    Mat_VarSetStructFieldByName(info, "objectAppearance", 0,
                                Mat_VarCreate(nullptr, MAT_C_UINT8, MAT_T_UINT8, 2, od, obj.data(), 0));
    Mat_VarSetStructFieldByName(conf, part ? "testInfo" : "trainingInfo", 0, info);
  }
  Mat_VarSetStructFieldByName(conf, "labelClasses", 0,
                              cellOfStrings(nullptr,
                                      {"Corridor", "HallEntrance", "ProfessorRoom", "StudentsRoom", "TechnicalRoom",
                                       "Toilet", "Secretary", "Videoconference", "Warehouse", "ElevatorArea"},
                                      true));
  Mat_VarSetStructFieldByName(conf, "labelObjects", 0,
                              cellOfStrings(nullptr, {"Extinguisher", "Chair", "Printer", "Bookshelf", "Urinal", "Trash", "Phone", "Fridge"}, true));
  ASSERT_EQ(Mat_VarWrite(mat, conf, MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(conf);
  Mat_Close(mat);
}

void clefFiles(const TempDir& d, std::size_t n) {
  for (const char* p : {"training", "test"})
    for (std::size_t i = 1; i <= n; ++i) {
      touchImage(d / (std::string(p) + "Depth/depth_" + std::to_string(i) + ".pcd"));
      touchImage(d / (std::string(p) + "Visual/visual_" + std::to_string(i) + ".png"));
    }
}

TEST(ImageClef, Version5And73StructsGiveClassesObjectsAndTwoSequences) {
  for (mat_ft version : {MAT_FT_MAT5, MAT_FT_MAT73}) {
    TempDir d("import-clef");
    clefFiles(d, 3);
    writeClefMat(d / "clef.mat", version, {1, 10, 2});
    semloc::ImportOptions o;
    o.manifest_dir = d.path();
    const auto m = load(semloc::importImageClef(d / "clef.mat", d.path(), o).manifest, d);
    EXPECT_EQ(m.classes.code.front(), "CR");
    EXPECT_EQ(m.classes.name[1], "HallEntrance") << "the dataset's names, ViDRILO's codes";
    EXPECT_EQ(m.objects.size(), 8u);
    const auto& t = m.sequence("training");
    ASSERT_EQ(t.size(), 3u);
    EXPECT_EQ(t[0].id, "depth_1");
    EXPECT_EQ(t[1].label, "EA");
    EXPECT_EQ(t[0].objects, (std::vector<std::string>{"Chair", "Fridge"}));
    EXPECT_EQ(t[2].objects, (std::vector<std::string>{"Chair"}));
    EXPECT_EQ(m.sequence("validation").size(), 3u);
    const auto ft = m.frameTable("training");
    EXPECT_EQ(ft.objects[0 * 8 + 1], 1);
    EXPECT_EQ(ft.objects[0 * 8 + 7], 1);
    EXPECT_EQ(ft.objects[1 * 8 + 7], 0);
  }
}

TEST(ImageClef, RefusesWhatItCannotInterpretNamingTheField) {
  TempDir d("import-clef-bad");
  clefFiles(d, 2);
  semloc::ImportOptions o;
  o.manifest_dir = d.path();
  writeClefMat(d / "c11.mat", MAT_FT_MAT5, {1, 11});
  EXPECT_NE(errorOf([&] { semloc::importImageClef(d / "c11.mat", d.path(), o); })
                .find("Configuration.trainingInfo frame 2: class 11.000000 is not 1..10 (labelClasses)"),
            std::string::npos);
  writeClefMat(d / "o7.mat", MAT_FT_MAT5, {1, 2}, 7);
  EXPECT_NE(errorOf([&] { semloc::importImageClef(d / "o7.mat", d.path(), o); })
                .find("Configuration.trainingInfo.objectAppearance is 7 x 2, expected 8 x 2"),
            std::string::npos);
  writeClefMat(d / "c3.mat", MAT_FT_MAT5, {1, 2, 3});  // a third frame whose files are not there
  EXPECT_NE(errorOf([&] { semloc::importImageClef(d / "c3.mat", d.path(), o); })
                .find("frame 3.depthPath: no file 'trainingDepth/depth_3.pcd'"),
            std::string::npos);
  writeText(d / "junk.mat", "MATLAB 5.0 MAT-file, but not really");
  EXPECT_NE(errorOf([&] { semloc::importImageClef(d / "junk.mat", d.path(), o); }).find("junk.mat"), std::string::npos);
}

// ------------------------------------------------------------------ NYU Depth v2
void writeNyuMat(const std::string& file, mat_ft version, const std::vector<std::string>& types,
                 const std::vector<std::string>& scenes) {
  mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, version);
  ASSERT_NE(mat, nullptr);
  const std::size_t H = 2, W = 2, N = types.size();
  std::vector<float> depths(H * W * N, 1.5f);
  std::vector<std::uint8_t> images(H * W * 3 * N, 7);
  std::size_t dd[3] = {H, W, N}, id[4] = {H, W, 3, N};
  for (matvar_t* v : {Mat_VarCreate("images", MAT_C_UINT8, MAT_T_UINT8, 4, id, images.data(), 0),
                      Mat_VarCreate("depths", MAT_C_SINGLE, MAT_T_SINGLE, 3, dd, depths.data(), 0),
                      cellOfStrings("sceneTypes", types, false), cellOfStrings("scenes", scenes, false)}) {
    ASSERT_EQ(Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(v);
  }
  Mat_Close(mat);
}

TEST(Nyu, ClassesFromSceneTypesAndASplitThatKeepsScenesTogether) {
  TempDir d("import-nyu");
  const std::vector<std::string> types = {"kitchen", "office", "kitchen", "kitchen", "office", "kitchen", "office"};
  const std::vector<std::string> scenes = {"kitchen_0001", "office_0001", "kitchen_0002", "kitchen_0001",
                                           "office_0002",  "kitchen_0003", "office_0002"};
  writeNyuMat(d / "nyu.mat", MAT_FT_MAT73, types, scenes);
  semloc::ImportOptions o;
  o.manifest_dir = d.path();
  const auto r = semloc::importNyuMat(d / "nyu.mat", 2, o);
  const auto m = load(r.manifest, d);
  EXPECT_EQ(m.classes.code, (std::vector<std::string>{"kitchen", "office"}));
  // every 2nd scene instance of a class, in name order, is test: kitchen_0002 and office_0002
  std::vector<std::string> test_ids, train_ids;
  for (const auto& f : m.sequence("test")) test_ids.push_back(f.id);
  for (const auto& f : m.sequence("train")) train_ids.push_back(f.id);
  EXPECT_EQ(test_ids, (std::vector<std::string>{"0002", "0004", "0006"}));
  EXPECT_EQ(train_ids, (std::vector<std::string>{"0000", "0001", "0003", "0005"}));
  const auto s = semloc::parseSourceSpec(m.sequence("test")[0].cloud);
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.encoding.kind, "metres");
  EXPECT_NEAR(s.camera.cx, 324.58244941119034, 1e-9) << "the toolbox's cx_rgb, 1-based, made 0-based";
  // the frame itself is read from the .mat by index
  const auto f = semloc::loadFrame(m.sequence("test")[0].cloud);
  EXPECT_EQ(f.cloud->size(), 4u);
  EXPECT_FLOAT_EQ((*f.cloud)[0].z, 1.5f);
  EXPECT_EQ((*f.cloud)[3].g, 7);

  // refused: a v5 .mat (frames are read from the HDF5 by index), mismatched sizes, a missing variable
  writeNyuMat(d / "v5.mat", MAT_FT_MAT5, types, scenes);
  EXPECT_NE(errorOf([&] { semloc::importNyuMat(d / "v5.mat", 2, o); }).find("is not a v7.3 (HDF5) .mat"), std::string::npos);
  writeNyuMat(d / "short.mat", MAT_FT_MAT73, types, {"kitchen_0001"});
  EXPECT_NE(errorOf([&] { semloc::importNyuMat(d / "short.mat", 2, o); })
                .find("sceneTypes has 7 entries and scenes 1, for 7 frames"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { semloc::importNyuMat(d / "nyu.mat", 1, o); }).find("--test-every"), std::string::npos);
}

// ------------------------------------------------------------------ merge
TEST(Merge, KeepsTheBaseClassesAndRefusesOthersNamingThem) {
  TempDir d("import-merge");
  const Json base = Json::parse(R"({"semloc_manifest":1,"name":"mine","classes":[{"code":"lab"},{"code":"hall"}],
      "sequences":{"a":[{"id":"1","cloud":"x/1.pcd","label":"lab"}]}})");
  writeText(d / "m.json", base.dump());
  const Json fresh = Json::parse(R"({"classes":[{"code":"hall"}],"sequences":{"b":[{"id":"1","cloud":"y.pcd","label":"hall"}]}})");
  const Json merged = semloc::mergeManifests(base, d / "m.json", fresh, d.path(), nullptr);
  EXPECT_EQ(merged["classes"], base["classes"]) << "the merged manifest's classes, not ViDRILO's";
  EXPECT_EQ(merged["sequences"].size(), 2u);
  const Json other = Json::parse(R"({"classes":[{"code":"yard"}],"sequences":{"c":[{"id":"1","cloud":"z.pcd","label":"yard"}]}})");
  EXPECT_NE(errorOf([&] { semloc::mergeManifests(base, d / "m.json", other, d.path(), nullptr); }).find("has no class 'yard'"),
            std::string::npos);
  const Json enc = Json::parse(R"({"classes":[{"code":"hall"}],"depth_encoding":{"kind":"sun"},
      "sequences":{"d":[{"id":"1","depth":"z.png","label":"hall"}]}})");
  EXPECT_NE(errorOf([&] { semloc::mergeManifests(base, d / "m.json", enc, d.path(), nullptr); }).find("\"depth_encoding\""),
            std::string::npos);
}

}  // namespace
