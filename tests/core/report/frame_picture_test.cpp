// show's picture and PLY (core/report frame_picture): drawn, decoded again
// with Cairo and checked pixel by pixel against what was drawn; the PLY read
// back with PCL's reader.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <cstring>
#include <set>

#include "png_read.hpp"
#include "semloc/frame_picture.hpp"
#include "test_support.hpp"

using namespace semloc;
using namespace semloc::test;

namespace {

Rgb rgbOf(const std::array<std::uint8_t, 3>& a) { return {a[0], a[1], a[2]}; }

/// A 40 x 30 frame: a colour gradient, a hole of invalid pixels, isolated keypoints.
FramePicture picture() {
  FramePicture p;
  p.width = 40;
  p.height = 30;
  p.rgb.resize(3 * 40 * 30);
  p.valid.assign(40 * 30, 1);
  for (int v = 0; v < 30; ++v)
    for (int u = 0; u < 40; ++u) {
      const std::size_t i = std::size_t(v) * 40 + u;
      p.rgb[3 * i] = std::uint8_t(6 * u);
      p.rgb[3 * i + 1] = std::uint8_t(8 * v);
      p.rgb[3 * i + 2] = std::uint8_t(100 + u + v);
      if (u >= 30 && v >= 20) p.valid[i] = 0;
    }
  p.k = 20;
  p.keypoints = {{5, 5, 3, true, 1.f}, {15, 5, 17, true, 2.f}, {25, 15, 0, true, 0.5f},
                 {5, 20, -1, false, 0.f}, {20, 25, -1, false, 0.f}};
  p.class_codes = {"CR", "OF", "KT"};
  p.class_names = {"Corridor", "Office", "Kitchen"};
  p.scores = {0.1f, 0.6f, 0.3f};
  p.predicted = 1;
  p.truth = 2;
  p.scores_title = "scores (probability)";
  p.caption = {"frame f1   sequence test", "us + fpfh, K = 20", "5 keypoints, 3 described, 2 dropped"};
  return p;
}

TEST(FramePicture, PixelsAreTheFramesKeypointsAndBars) {
  TempDir d("semloc-picture");
  const FramePicture p = picture();
  const std::string path = d / "f1.png";
  writeFramePng(path, p);
  const Png png = readPng(path);
  const FrameLayout l = frameLayout(p);
  ASSERT_EQ(png.width, l.width);
  ASSERT_EQ(png.height, l.height);
  EXPECT_EQ(l.scale, 8);  // 480 / 40 = 12, at most 8

  // the image area: the frame's colours (the hole neutral) away from the keypoints' marks
  std::size_t checked = 0;
  for (int v = 0; v < p.height; ++v)
    for (int u = 0; u < p.width; ++u) {
      bool near = false;
      for (const auto& k : p.keypoints) {
        const auto [cx, cy] = l.centre(k.u, k.v);
        const int x0 = l.image_x + u * l.scale, y0 = l.image_y + v * l.scale;
        near |= x0 + l.scale + 8 > cx && x0 - 8 < cx && y0 + l.scale + 8 > cy && y0 - 8 < cy;
      }
      if (near) continue;
      const std::size_t i = std::size_t(v) * p.width + u;
      const Rgb want = p.valid[i] ? Rgb{p.rgb[3 * i], p.rgb[3 * i + 1], p.rgb[3 * i + 2]} : kInvalidColour;
      for (int dy = 0; dy < l.scale; ++dy)
        for (int dx = 0; dx < l.scale; ++dx) {
          ASSERT_EQ(rgbOf(png.at(l.image_x + u * l.scale + dx, l.image_y + v * l.scale + dy)), want)
              << "frame pixel " << u << "," << v;
          ++checked;
        }
    }
  EXPECT_GT(checked, 50000u);

  // a described keypoint: its word's colour at its centre, black outline beyond its radius
  for (const auto& k : p.keypoints) {
    const auto [cx, cy] = l.centre(k.u, k.v);
    SCOPED_TRACE("keypoint at " + std::to_string(k.u) + "," + std::to_string(k.v));
    if (k.described) {
      const Rgb w = wordColour(static_cast<std::uint32_t>(k.word));
      EXPECT_EQ(rgbOf(png.at(cx, cy)), w);
      EXPECT_EQ(rgbOf(png.at(cx - 1, cy - 1)), w);
      EXPECT_EQ(rgbOf(png.at(cx + 2, cy)), w);
      EXPECT_NE(rgbOf(png.at(cx + l.marker_radius, cy)), w);  // the outline
    } else {  // dropped: a white cross outlined in black
      EXPECT_EQ(rgbOf(png.at(cx, cy)), (Rgb{255, 255, 255}));
      EXPECT_EQ(rgbOf(png.at(cx - 1, cy - 1)), (Rgb{255, 255, 255}));
      EXPECT_EQ(rgbOf(png.at(cx + l.marker_radius - 1, cy)), (Rgb{255, 255, 255}));
      EXPECT_EQ(rgbOf(png.at(cx + l.marker_radius, cy)), (Rgb{0, 0, 0}));
      EXPECT_EQ(rgbOf(png.at(cx, cy + l.marker_radius)), (Rgb{0, 0, 0}));
      EXPECT_EQ(rgbOf(png.at(cx - l.marker_radius - 1, cy)), (Rgb{0, 0, 0}));
    }
  }

  // the bars: one per class, as long as its score (full scale 1: probabilities), the predicted one highlighted
  ASSERT_EQ(l.bar_y.size(), 3u);
  EXPECT_EQ(l.bar_full, 1.0);
  std::vector<int> lengths;
  for (std::size_t c = 0; c < 3; ++c) {
    const int y = l.bar_y[c] + l.bar_h / 2;
    const Rgb fill = static_cast<int>(c) == p.predicted ? kPredictedBar : kOtherBar;
    int len = 0;
    while (len < l.bar_len + 5 && rgbOf(png.at(l.bar_x + len, y)) == fill) ++len;
    lengths.push_back(len);
    EXPECT_EQ(len, static_cast<int>(std::lround(l.bar_len * p.scores[c])));
    EXPECT_EQ(rgbOf(png.at(l.bar_x + len + 1, y)), (Rgb{235, 235, 235}));  // the rest of the track
    // the true class's black triangle, nothing there for the others
    EXPECT_EQ(rgbOf(png.at(l.truth_x - 2, y)), (static_cast<int>(c) == p.truth ? Rgb{0, 0, 0} : Rgb{255, 255, 255}));
  }
  EXPECT_EQ(lengths, (std::vector<int>{16, 96, 48}));

  // the same bytes again; no temporary left
  writeFramePng(d / "again.png", p);
  EXPECT_TRUE(sameBytes(path, d / "again.png"));
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(d.path())) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 2u);
}

TEST(FramePicture, ScoresOutsideZeroOneAreScaledToTheLargest) {
  TempDir d("semloc-picture");
  FramePicture p = picture();
  p.scores = {2.f, 8.f, 4.f};
  p.predicted = 1;
  const FrameLayout l = frameLayout(p);
  EXPECT_EQ(l.bar_full, 8.0);
  writeFramePng(d / "f.png", p);
  const Png png = readPng(d / "f.png");
  for (std::size_t c = 0; c < 3; ++c) {
    const Rgb fill = static_cast<int>(c) == p.predicted ? kPredictedBar : kOtherBar;
    int len = 0;
    while (len < l.bar_len + 5 && rgbOf(png.at(l.bar_x + len, l.bar_y[c] + 3)) == fill) ++len;
    EXPECT_EQ(len, static_cast<int>(std::lround(l.bar_len * p.scores[c] / 8.0))) << c;
  }
}

TEST(FramePicture, WordColoursAreDistinctForNeighbours) {
  for (std::uint32_t w = 0; w + 1 < 4096; ++w) ASSERT_NE(wordColour(w), wordColour(w + 1)) << w;
  std::set<Rgb> first;
  for (std::uint32_t w = 0; w < 50; ++w) first.insert(wordColour(w));
  EXPECT_EQ(first.size(), 50u);
  EXPECT_EQ(wordColour(7), wordColour(7));
}

TEST(FramePicture, BadSizesAreRefusedNamingTheFileAndWritingNothing) {
  TempDir d("semloc-picture");
  FramePicture p = picture();
  p.rgb.pop_back();
  const std::string e = errorOf([&] { writeFramePng(d / "bad.png", p); });
  EXPECT_NE(e.find("bad.png: "), std::string::npos) << e;
  p = picture();
  p.scores.pop_back();
  const std::string e2 = errorOf([&] { writeFramePng(d / "bad.png", p); });
  EXPECT_NE(e2.find("2 scores for 3 classes"), std::string::npos) << e2;
  EXPECT_FALSE(fs::exists(d / "bad.png"));
  EXPECT_NE(errorOf([&] { writeKeypointsPly(d / "bad.ply", {0, 0, 1}, {}, {}); }).find("bad.ply: "), std::string::npos);
  EXPECT_FALSE(fs::exists(d / "bad.ply"));
}

TEST(FramePicture, PlyReadsBackWithItsColoursAndWords) {
  TempDir d("semloc-picture");
  const std::vector<float> xyz = {0.5f, -0.25f, 1.5f, 1.f, 2.f, 3.f, -1.f, 0.125f, 2.75f};
  const std::vector<Rgb> colours = {wordColour(3), kDroppedPly, wordColour(11)};
  const std::vector<std::int32_t> words = {3, -1, 11};
  writeKeypointsPly(d / "k.ply", xyz, colours, words);
  EXPECT_EQ(readText(d / "k.ply").rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  pcl::PCLPointCloud2 c;
  pcl::PLYReader r;
  ASSERT_EQ(r.read(d / "k.ply", c), 0);
  ASSERT_EQ(c.width * c.height, 3u);
  auto field = [&](const std::string& name) -> const pcl::PCLPointField* {
    for (const auto& f : c.fields)
      if (f.name == name) return &f;
    return nullptr;
  };
  for (const char* f : {"x", "y", "z", "word"}) ASSERT_NE(field(f), nullptr) << f;
  const pcl::PCLPointField* rgb = field("rgb") ? field("rgb") : field("rgba");
  ASSERT_NE(rgb, nullptr);
  for (std::size_t i = 0; i < 3; ++i) {
    const std::uint8_t* p = c.data.data() + i * c.point_step;
    float v[3];
    for (int a = 0; a < 3; ++a) std::memcpy(&v[a], p + field(std::string(1, char('x' + a)))->offset, 4);
    EXPECT_EQ(v[0], xyz[3 * i]);
    EXPECT_EQ(v[1], xyz[3 * i + 1]);
    EXPECT_EQ(v[2], xyz[3 * i + 2]);
    std::uint32_t packed = 0;
    std::memcpy(&packed, p + rgb->offset, 4);
    EXPECT_EQ((Rgb{std::uint8_t(packed >> 16), std::uint8_t(packed >> 8), std::uint8_t(packed)}), colours[i]);
    std::int32_t w = 0;
    std::memcpy(&w, p + field("word")->offset, 4);
    EXPECT_EQ(w, words[i]);
  }
}

}  // namespace
