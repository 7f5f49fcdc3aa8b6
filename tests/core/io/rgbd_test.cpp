// core/io rgbd: depth encodings, image decoding (PNM by its definition),
// back-projection, image frames from files and from a v7.3 .mat written here,
// source specs, and the errors that name the file.
#include <gtest/gtest.h>
#include <matio.h>

#include <cmath>
#include <cstring>

#include "semloc/error.hpp"
#include "semloc/manifest.hpp"
#include "semloc/rgbd.hpp"
#include "test_support.hpp"

namespace {

using semloc::DepthEncoding;
using semloc::test::TempDir;
using semloc::test::writeText;

using semloc::test::errorOf;

/// A binary PGM (16-bit big-endian as the format says, or byte-swapped) / PPM.
std::string pgm16(int w, int h, const std::vector<std::uint16_t>& v, bool little_endian = false) {
  std::string s = "P5\n# a comment\n" + std::to_string(w) + " " + std::to_string(h) + "\n65535\n";
  for (auto x : v) {
    const char hi = static_cast<char>(x >> 8), lo = static_cast<char>(x & 255);
    s += little_endian ? lo : hi;
    s += little_endian ? hi : lo;
  }
  return s;
}
std::string ppm(int w, int h, const std::vector<std::uint8_t>& rgb) {
  return "P6 " + std::to_string(w) + " " + std::to_string(h) + " 255\n" + std::string(rgb.begin(), rgb.end());
}

TEST(DepthEncoding, EachKindAsDocumented) {
  DepthEncoding tum;
  tum.depth_scale = 5000;
  EXPECT_FLOAT_EQ(tum.metres(5000), 1.0f);
  EXPECT_FLOAT_EQ(tum.metres(12345), static_cast<float>(12345 / 5000.0));
  EXPECT_TRUE(std::isnan(tum.metres(0))) << "0 = no reading";
  DepthEncoding sun;
  sun.kind = "sun";
  const std::uint16_t mm = 2345, stored = static_cast<std::uint16_t>((mm << 3) | (mm >> 13));
  EXPECT_FLOAT_EQ(sun.metres(stored), 2.345f);
  DepthEncoding nyu;
  nyu.kind = "nyu_raw";
  EXPECT_FLOAT_EQ(nyu.metres(800), static_cast<float>(351.3 / (1092.5 - 800)));
  EXPECT_TRUE(std::isnan(nyu.metres(2047))) << "2047: the Kinect's no reading";
  EXPECT_TRUE(std::isnan(nyu.metres(1100))) << "beyond 1092.5 the formula goes negative";
  EXPECT_TRUE(std::isnan(nyu.metres(0)));
  nyu.swap_bytes = true;
  EXPECT_FLOAT_EQ(nyu.metres(static_cast<std::uint16_t>((800 >> 8) | (800 << 8))), static_cast<float>(351.3 / 292.5));
  DepthEncoding range;
  range.min_depth = 0.5;
  range.max_depth = 2.0;
  EXPECT_TRUE(std::isnan(range.metres(499)));
  EXPECT_FLOAT_EQ(range.metres(500), 0.5f);
  EXPECT_FLOAT_EQ(range.metres(2000), 2.0f) << "the range is inclusive";
  EXPECT_TRUE(std::isnan(range.metres(2001)));
}

TEST(DepthEncoding, JsonRefusesWhatItCannotRead) {
  const auto bad = [](const std::string& j) {
    return errorOf([&] { DepthEncoding::fromJson(semloc::Json::parse(j), "m.json", "depth_encoding"); });
  };
  EXPECT_NE(bad(R"({"kind":"cm"})").find("m.json: depth_encoding: \"kind\" 'cm' is not one of"), std::string::npos);
  EXPECT_NE(bad(R"({"depth_scale":0})").find("positive"), std::string::npos);
  EXPECT_NE(bad(R"({"min_depth":3,"max_depth":2})").find("min_depth < max_depth"), std::string::npos);
  EXPECT_NE(bad(R"({"scale":5000})").find("unknown key \"scale\""), std::string::npos);
  const auto e = DepthEncoding::fromJson(semloc::Json::parse(R"({"kind":"sun","max_depth":8})"), "m", "d");
  EXPECT_EQ(e.kind, "sun");
  EXPECT_EQ(DepthEncoding::fromJson(e.toJson(), "m", "d").toJson(), e.toJson()) << "round trip";
}

TEST(Images, PnmIsReadByItsDefinition) {
  const auto im = semloc::decodeImage(pgm16(3, 2, {1, 256, 2047, 65535, 0, 7}), "d.pgm");
  EXPECT_TRUE(im.sixteen_bit);
  EXPECT_EQ(im.channels, 1);
  EXPECT_EQ(im.data, (std::vector<std::uint16_t>{1, 256, 2047, 65535, 0, 7})) << "big-endian, as pgm(5) says";
  const auto c = semloc::decodeImage(ppm(2, 1, {1, 2, 3, 4, 5, 6}), "c.ppm");
  EXPECT_EQ(c.channels, 3);
  EXPECT_FALSE(c.sixteen_bit);
  EXPECT_EQ(c.data, (std::vector<std::uint16_t>{1, 2, 3, 4, 5, 6}));
  EXPECT_NE(errorOf([] { semloc::decodeImage(pgm16(3, 2, {1, 2, 3}), "t.pgm"); }).find("t.pgm: PNM data truncated"),
            std::string::npos);
  EXPECT_NE(errorOf([] { semloc::decodeImage("P5 0 3 255\n", "z.pgm"); }).find("z.pgm"), std::string::npos);
  EXPECT_NE(errorOf([] { semloc::decodeImage("not an image", "x.png"); }).find("x.png: cannot decode as an image"),
            std::string::npos);
}

TEST(Images, JpegAndPngOfTheRealSampleFrames) {
  const std::string o = semloc::test::sourceDir() + "/tests/data/rgbd/open3d/";
  const auto jpg = semloc::readImage(o + "SUN_color.jpg");  // libjpeg-turbo
  EXPECT_EQ(jpg.width, 640);
  EXPECT_EQ(jpg.height, 480);
  EXPECT_EQ(jpg.channels, 3);
  EXPECT_FALSE(jpg.sixteen_bit);
  const auto png = semloc::readImage(o + "TUM_depth.png");  // stb
  EXPECT_EQ(png.channels, 1);
  EXPECT_TRUE(png.sixteen_bit);
  EXPECT_EQ(semloc::imageSize(o + "NYU_depth.pgm"), std::make_pair(640, 480));
  const std::string bytes = semloc::test::readText(o + "SUN_color.jpg");
  EXPECT_NE(errorOf([&] { semloc::decodeImage(bytes.substr(0, 300), "cut.jpg"); }).find("cut.jpg: cannot decode"),
            std::string::npos);
  // a PNG chunk claiming more than the file holds is refused before stb allocates for it
  const std::string png_bytes = semloc::test::readText(semloc::test::sourceDir() + "/tests/fuzz/corpus/image/regress-png-idat-claims-2gib");
  EXPECT_NE(errorOf([&] { semloc::decodeImage(png_bytes, "x.png"); }).find("x.png: PNG chunk at byte"), std::string::npos);
  const std::string tum = semloc::test::readText(o + "TUM_color.png");
  EXPECT_NE(errorOf([&] { semloc::decodeImage(tum.substr(0, tum.size() - 20), "t.png"); }).find("t.png: PNG"),
            std::string::npos);
}

TEST(BackProject, PinholeAsPclAndOpenNi) {
  semloc::Camera cam;
  cam.fx = 500;
  cam.fy = 400;
  cam.cx = 1.5;
  cam.cy = 0.5;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> z = {1.0f, 2.0f, nan, 4.0f, 0.5f, 1.5f};
  const std::vector<std::uint8_t> rgb = {10, 20, 30, 0, 0, 0, 1, 2, 3, 0, 0, 0, 0, 0, 0, 250, 251, 252};
  const auto c = semloc::backProject(z, rgb, 3, 2, cam);
  ASSERT_EQ(c->width, 3u);
  ASSERT_EQ(c->height, 2u);
  EXPECT_FALSE(c->is_dense);
  EXPECT_FLOAT_EQ((*c)[0].x, static_cast<float>((0 - 1.5) * 1.0 / 500));
  EXPECT_FLOAT_EQ((*c)[0].y, static_cast<float>((0 - 0.5) * 1.0 / 400));
  EXPECT_FLOAT_EQ((*c)[5].x, static_cast<float>((2 - 1.5) * 1.5 / 500));
  EXPECT_FLOAT_EQ((*c)[5].y, static_cast<float>((1 - 0.5) * 1.5 / 400));
  EXPECT_FLOAT_EQ((*c)[5].z, 1.5f);
  EXPECT_TRUE(std::isnan((*c)[2].x) && std::isnan((*c)[2].y) && std::isnan((*c)[2].z));
  EXPECT_EQ((*c)[0].r, 10);
  EXPECT_EQ((*c)[5].b, 252);
  EXPECT_EQ((*c)[2].g, 2) << "colour stays at a pixel without depth";
}

TEST(ImageFrame, FromFilesWithErrorsThatNameThem) {
  TempDir d("rgbd-frame");
  writeText(d / "d.pgm", pgm16(2, 2, {1000, 0, 2000, 3000}));
  writeText(d / "c.ppm", ppm(2, 2, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}));
  writeText(d / "small.ppm", ppm(1, 2, {1, 2, 3, 4, 5, 6}));
  semloc::ImageFrameSource s;
  s.depth = d / "d.pgm";
  s.color = d / "c.ppm";
  s.camera.width = 2;
  s.camera.height = 2;
  const auto f = semloc::loadImageFrame(s);
  EXPECT_TRUE(f.has_color);
  EXPECT_EQ(f.path, s.depth);
  EXPECT_FLOAT_EQ((*f.cloud)[3].z, 3.0f);
  EXPECT_TRUE(std::isnan((*f.cloud)[1].z));
  EXPECT_EQ((*f.cloud)[3].r, 10);
  // the same through the spec string every artifact holds
  const std::string spec = semloc::sourceSpec(s);
  EXPECT_TRUE(semloc::isImageSpec(spec));
  EXPECT_FALSE(semloc::isImageSpec("frames/a.pcd"));
  const auto g = semloc::loadFrame(spec);
  ASSERT_EQ(g.cloud->size(), 4u);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_EQ(std::memcmp(&(*g.cloud)[i], &(*f.cloud)[i], sizeof(float) * 3), 0);
  EXPECT_EQ(semloc::frameFiles(spec), (std::vector<std::string>{s.depth, s.color}));

  auto bad = s;
  bad.color = d / "small.ppm";
  EXPECT_NE(errorOf([&] { semloc::loadImageFrame(bad); }).find(bad.color + ": colour image is 1 x 2"), std::string::npos);
  bad = s;
  bad.depth = d / "c.ppm";
  EXPECT_NE(errorOf([&] { semloc::loadImageFrame(bad); }).find(bad.depth + ": depth image has 3 channels"),
            std::string::npos);
  bad = s;
  bad.depth = d / "none.png";
  EXPECT_NE(errorOf([&] { semloc::loadImageFrame(bad); }).find("none.png: no such image file"), std::string::npos);
  writeText(d / "d8.pgm", std::string("P5 2 2 255\n") + std::string(4, '\x01'));
  bad = s;
  bad.depth = d / "d8.pgm";
  EXPECT_NE(errorOf([&] { semloc::loadImageFrame(bad); }).find("8-bit samples, expected 16-bit"), std::string::npos);
}

TEST(ImageFrame, FromAVersion73MatWrittenHere) {
  TempDir d("rgbd-mat");
  const std::string file = d / "nyu.mat";
  mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, MAT_FT_MAT73);
  ASSERT_NE(mat, nullptr);
  const std::size_t H = 2, W = 3, N = 2;
  std::vector<float> depths(H * W * N);
  std::vector<std::uint8_t> images(H * W * 3 * N);
  // MATLAB's column-major order: depths(v, u, n), images(v, u, c, n)
  for (std::size_t n = 0; n < N; ++n)
    for (std::size_t u = 0; u < W; ++u)
      for (std::size_t v = 0; v < H; ++v) {
        depths[v + H * (u + W * n)] = static_cast<float>(1 + n + 0.1 * u + 0.01 * v);
        for (std::size_t c = 0; c < 3; ++c)
          images[v + H * (u + W * (c + 3 * n))] = static_cast<std::uint8_t>(100 * n + 10 * u + v + 3 * c);
      }
  depths[1 + H * (2 + W * 1)] = 0;  // no reading at (v=1, u=2) of frame 1
  std::size_t dd[3] = {H, W, N}, id[4] = {H, W, 3, N};
  matvar_t* a = Mat_VarCreate("depths", MAT_C_SINGLE, MAT_T_SINGLE, 3, dd, depths.data(), 0);
  matvar_t* b = Mat_VarCreate("images", MAT_C_UINT8, MAT_T_UINT8, 4, id, images.data(), 0);
  ASSERT_EQ(Mat_VarWrite(mat, a, MAT_COMPRESSION_NONE), 0);
  ASSERT_EQ(Mat_VarWrite(mat, b, MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(a);
  Mat_VarFree(b);
  Mat_Close(mat);

  semloc::ImageFrameSource s;
  s.mat = file;
  s.index = 1;
  s.encoding.kind = "metres";
  s.camera.width = static_cast<int>(W);
  s.camera.height = static_cast<int>(H);
  const auto f = semloc::loadImageFrame(s);
  ASSERT_EQ(f.cloud->width, W);
  ASSERT_EQ(f.cloud->height, H);
  const auto& p = (*f.cloud)[1 * W + 1];  // v = 1, u = 1
  EXPECT_FLOAT_EQ(p.z, static_cast<float>(2 + 0.1 + 0.01));
  EXPECT_EQ(p.r, 100 + 10 + 1);
  EXPECT_EQ(p.g, 100 + 10 + 1 + 3);
  EXPECT_TRUE(std::isnan((*f.cloud)[1 * W + 2].z));
  EXPECT_EQ(semloc::frameFiles(semloc::sourceSpec(s)), std::vector<std::string>{file});
  s.index = 2;
  EXPECT_NE(errorOf([&] { semloc::loadImageFrame(s); }).find(file + ": variable 'depths' has 2 frames, no frame 2"),
            std::string::npos);
  s.index = 0;
  s.mat_depth = "nothere";
  EXPECT_NE(errorOf([&] { semloc::loadImageFrame(s); }).find("has no variable 'nothere'"), std::string::npos);
}

TEST(Manifest, ImageFramesAndObjects) {
  TempDir d("rgbd-manifest");
  const std::string text = R"({"classes":[{"code":"A"}],"camera":{"fx":500},
    "depth_encoding":{"kind":"scale","depth_scale":5000},"objects":["Chair","Fridge"],
    "sequences":{"s":[{"id":"1","depth":"d/1.png","color":"c/1.png","label":"A","timestamp":2.5,"objects":["Fridge"]},
                      {"id":"2","depth":"d/2.png","camera":{"cx":300},"objects":[]},
                      {"id":"3","mat":"n.mat","index":4}]}})";
  const auto m = semloc::parseManifest(text, d / "m.json");
  const auto& fr = m.sequence("s");
  ASSERT_EQ(fr.size(), 3u);
  const auto s0 = semloc::parseSourceSpec(fr[0].cloud);
  EXPECT_EQ(s0.depth, d / "d/1.png");
  EXPECT_EQ(s0.color, d / "c/1.png");
  EXPECT_EQ(s0.encoding.depth_scale, 5000);
  EXPECT_EQ(s0.camera.fx, 500);
  EXPECT_EQ(semloc::parseSourceSpec(fr[1].cloud).camera.cx, 300);
  EXPECT_EQ(semloc::parseSourceSpec(fr[1].cloud).camera.fx, 500) << "a frame's camera over the manifest's";
  const auto s2 = semloc::parseSourceSpec(fr[2].cloud);
  EXPECT_EQ(s2.mat, d / "n.mat");
  EXPECT_EQ(s2.index, 4);
  const auto t = m.frameTable("s");
  EXPECT_EQ(t.object_names, (std::vector<std::string>{"Chair", "Fridge"}));
  EXPECT_EQ(t.objects, (std::vector<std::int32_t>{0, 1, 0, 0, 0, 0}));
  ASSERT_EQ(t.timestamp.size(), 3u);
  EXPECT_EQ(t.timestamp[0], 2.5);
  EXPECT_TRUE(std::isnan(t.timestamp[1]));
  const auto t12 = t.slice(1, 3);
  EXPECT_EQ(t12.id, (std::vector<std::string>{"2", "3"}));
  EXPECT_EQ(t12.objects, (std::vector<std::int32_t>{0, 0, 0, 0}));

  const auto bad = [&](const std::string& frame, const std::string& extra = "") {
    return errorOf([&] {
      semloc::parseManifest(R"({"classes":[{"code":"A"}],"objects":["Chair"])" + extra + R"(,"sequences":{"s":[)" + frame + "]}}",
                            "m.json");
    });
  };
  EXPECT_NE(bad(R"({"id":"1","cloud":"a.pcd","depth":"a.png"})").find("m.json: sequences.s[0]: a frame names one source"),
            std::string::npos);
  EXPECT_NE(bad(R"({"id":"1","cloud":"a.pcd","color":"a.png"})").find("\"color\" is for image frames"), std::string::npos);
  EXPECT_NE(bad(R"({"id":"1","mat":"a.mat"})").find("\"index\" must be a whole number >= 0"), std::string::npos);
  EXPECT_NE(bad(R"({"id":"1","depth":"a.png","objects":["Sofa"]})").find("object 'Sofa' is not in \"objects\" (Chair)"),
            std::string::npos);
  EXPECT_NE(bad(R"({"id":"1","depth":"a.png"},{"id":"2","depth":"./a.png"})").find("source './a.png' is already listed by sequences.s[0] ('1')"),
            std::string::npos);
  EXPECT_NE(bad(R"({"id":"1","mat":"a.mat","index":1},{"id":"2","mat":"a.mat","index":1})").find("already listed"),
            std::string::npos);
  EXPECT_NE(bad(R"({"id":"1","depth":"a.png"})", R"(,"depth_encoding":{"kind":"inches"})").find("'inches'"),
            std::string::npos);
}

}  // namespace
