// core/learn pyramid: SPEC parsing and its refusals, Lazebnik's level
// weights, the cell of a pixel and of a depth, a keypoint's pixel (cloud
// index or projection), and encodePyramid on a hand-computed frame for an L1
// encoder (counts) and a signed one (L2 of the whole vector).
#include "semloc/pyramid.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "semloc/error.hpp"
#include "semloc/schema.hpp"
#include "test_support.hpp"

using namespace semloc;

namespace {

/// A toy L1 encoder over 1-D descriptors: 2 bins (x < 0, x >= 0), counts / n.
class Sign final : public Encoder {
 public:
  void prepare(const Dictionary&) override {}
  std::size_t dim() const override { return 2; }
  void encode(const float* x, std::size_t rows, float* out) const override {
    out[0] = out[1] = 0;
    for (std::size_t i = 0; i < rows; ++i) out[x[i] >= 0] += 1.f;
    for (int j = 0; j < 2; ++j) out[j] = rows ? out[j] / float(rows) : 0.f;
  }
};

/// A toy signed encoder: (sum of x, -1) / its L2 norm (zeros when empty).
class Signed final : public Encoder {
 public:
  void prepare(const Dictionary&) override {}
  std::size_t dim() const override { return 2; }
  bool nonNegative() const override { return false; }
  void encode(const float* x, std::size_t rows, float* out) const override {
    double s = 0;
    for (std::size_t i = 0; i < rows; ++i) s += x[i];
    const double n = std::sqrt(s * s + 1);
    out[0] = rows ? float(s / n) : 0.f;
    out[1] = rows ? float(-1 / n) : 0.f;
  }
};

}  // namespace

TEST(Pyramid, SpecsParseToTheirGridsAndCanonicalText) {
  EXPECT_TRUE(Pyramid::parse("none").none());
  EXPECT_EQ(Pyramid::parse("none").str(), "none");
  const auto spm = Pyramid::parse("spm");
  ASSERT_EQ(spm.grids().size(), 3u);
  EXPECT_EQ(spm.str(), "1x1,2x2,1x3");
  EXPECT_EQ(spm.cells(), 8u);
  EXPECT_EQ(spm.grids()[2].cols, 1);
  EXPECT_EQ(spm.grids()[2].rows, 3);
  const auto d = Pyramid::parse("spm+depth");
  EXPECT_EQ(d.depthEdges(), kDefaultDepthEdges);
  EXPECT_EQ(d.cells(), 24u);
  EXPECT_EQ(d.str(), "1x1,2x2,1x3+depth=2,4");
  EXPECT_EQ(Pyramid::parse(d.str()).str(), d.str());
  const auto e = Pyramid::parse("2x2+depth=1.5,3");
  EXPECT_EQ(e.depthEdges(), (std::vector<double>{1.5, 3.0}));
  EXPECT_EQ(e.cells(), 12u);
  EXPECT_EQ(e.str(), "2x2+depth=1.5,3");
}

TEST(Pyramid, BadSpecsAreRefusedNamingTheOption) {
  for (const char* bad : {"", "spm2", "1x", "x2", "0x1", "1x0", "01x1", "1x1,", "1*1", "2x2+", "2x2+dept",
                          "+depth", "1x1+depth=", "1x1+depth=2,1", "1x1+depth=0", "1x1+depth=-1", "1x1+depth=a",
                          "1x1+depth=2,2", "1000x1", "400x400"}) {
    const std::string msg = test::errorOf([&] { Pyramid::parse(bad); });
    EXPECT_NE(msg.find("--pyramid '" + std::string(bad) + "'"), std::string::npos) << bad << ": " << msg;
  }
}

// Lazebnik et al. 2006: levels 0..L weighted 1/2^L, then 1/2^(L-l+1); the
// 1x3 bands are level floor(log2 3) = 1, like 2x2: spm weighs its grids alike.
TEST(Pyramid, LevelWeightsAreLazebniksNormalizedToOne) {
  auto near = [](const std::vector<double>& a, const std::vector<double>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_DOUBLE_EQ(a[i], b[i]) << i;
  };
  near(Pyramid::parse("1x1").weights(), {1.0});
  near(Pyramid::parse("1x1,2x2").weights(), {0.5, 0.5});
  near(Pyramid::parse("1x1,2x2,4x4").weights(), {0.25, 0.25, 0.5});
  near(Pyramid::parse("spm").weights(), {1.0 / 3, 1.0 / 3, 1.0 / 3});
  near(Pyramid::parse("1x1,4x4").weights(), {0.25 / 0.75, 0.5 / 0.75});
}

TEST(Pyramid, CellOfAPixelAndADepth) {
  const auto p = Pyramid::parse("1x1,2x2,1x3+depth=2,4");  // 8 cells x 3 bands
  const int W = 200, H = 150;
  auto at = [](double c, double r, double z) { return PixelPosition{c, r, z}; };
  EXPECT_EQ(p.cellOf(0, at(10, 10, 1.0), W, H), 0u);
  EXPECT_EQ(p.cellOf(0, at(10, 10, 2.0), W, H), 1u);  // an edge starts the farther band
  EXPECT_EQ(p.cellOf(0, at(10, 10, 9.0), W, H), 2u);
  // 2x2: cells 1..4 row by row from the top, columns from the left
  EXPECT_EQ(p.cellOf(1, at(99.9, 74.9, 1), W, H), 1u * 3);
  EXPECT_EQ(p.cellOf(1, at(100, 74.9, 1), W, H), 2u * 3);
  EXPECT_EQ(p.cellOf(1, at(99.9, 75, 1), W, H), 3u * 3);
  EXPECT_EQ(p.cellOf(1, at(150, 140, 3), W, H), 4u * 3 + 1);
  // 1x3 bands: rows [0, 50), [50, 100), [100, 150)
  EXPECT_EQ(p.cellOf(2, at(0, 49.99, 1), W, H), 5u * 3);
  EXPECT_EQ(p.cellOf(2, at(199, 50, 1), W, H), 6u * 3);
  EXPECT_EQ(p.cellOf(2, at(199, 149.5, 1), W, H), 7u * 3);
  // outside the frame: the nearest border cell
  EXPECT_EQ(p.cellOf(1, at(-3, -1, 1), W, H), 1u * 3);
  EXPECT_EQ(p.cellOf(2, at(250, 400, 1), W, H), 7u * 3);
}

TEST(Pyramid, KeypointPixelFromTheCloudIndexOrTheProjection) {
  Camera c;
  c.width = 200, c.height = 150, c.fx = c.fy = 100, c.cx = 99.5, c.cy = 74.5;
  const float xyz[3] = {0.5f, -0.25f, 2.0f};
  auto p = keypointPosition(xyz, 3 * 200 + 7, c);  // row 3, column 7
  EXPECT_EQ(p.col, 7.5);
  EXPECT_EQ(p.row, 3.5);
  EXPECT_EQ(p.depth, 2.0);
  p = keypointPosition(xyz, -1, c);  // u = 100 * 0.5 / 2 + 99.5 = 124.5, v = -12.5 + 74.5 = 62
  EXPECT_DOUBLE_EQ(p.col, 125.0);
  EXPECT_DOUBLE_EQ(p.row, 62.5);
  EXPECT_NE(test::errorOf([&] { keypointPosition(xyz, 200 * 150, c); }).find("beyond the camera's 200 x 150"),
            std::string::npos);
  const float behind[3] = {0, 0, 0};
  EXPECT_NE(test::errorOf([&] { keypointPosition(behind, -1, c); }).find("not in front of the camera"),
            std::string::npos);
}

// A 4 x 4 frame, 1x1 + 2x2 (weights 1/2, 1/2), five 1-D descriptors:
//   x:   -1 (top left), 2 (top left), 3 (top right), -4 (bottom right), 5 (bottom right)
// 1x1 cell: 2 negative, 3 positive of 5: (2/5, 3/5) x 1/2
// 2x2 cells (frame-level normalization: cell histogram x n_cell / 5, x 1/2):
//   top left (1/2, 1/2) x 2/5; top right (0, 1) x 1/5; bottom left empty; bottom right (1/2, 1/2) x 2/5
TEST(Pyramid, L1CellsKeepTheFrameNormalizationAndSumToOne) {
  const auto p = Pyramid::parse("1x1,2x2");
  const float x[5] = {-1, 2, 3, -4, 5};
  const PixelPosition pos[5] = {{0.5, 0.5, 1}, {1.5, 1.5, 1}, {3.5, 0.5, 1}, {2.5, 3.5, 1}, {3.5, 2.5, 1}};
  Sign e;
  std::vector<float> out(10, -1.f);
  encodePyramid(e, p, x, 5, 1, pos, 4, 4, out.data());
  const std::vector<double> want = {0.2, 0.3, 0.1, 0.1, 0, 0.1, 0, 0, 0.1, 0.1};
  double sum = 0;
  for (std::size_t j = 0; j < 10; ++j) {
    EXPECT_NEAR(out[j], want[j], 1e-7) << j;
    sum += out[j];
  }
  EXPECT_NEAR(sum, 1.0, 1e-6);
  // an empty frame: zeros
  encodePyramid(e, p, x, 0, 1, pos, 4, 4, out.data());
  for (float v : out) EXPECT_EQ(v, 0.f);
}

// The same frame with the signed toy encoder: per cell (s, -1)/sqrt(s^2+1) x 1/2,
// the empty cell 0, then the whole vector over its L2 norm.
TEST(Pyramid, SignedCellsWeightedThenTheWholeVectorL2Normalized) {
  const auto p = Pyramid::parse("1x1,2x2");
  const float x[5] = {-1, 2, 3, -4, 5};
  const PixelPosition pos[5] = {{0.5, 0.5, 1}, {1.5, 1.5, 1}, {3.5, 0.5, 1}, {2.5, 3.5, 1}, {3.5, 2.5, 1}};
  Signed e;
  std::vector<float> out(10);
  encodePyramid(e, p, x, 5, 1, pos, 4, 4, out.data());
  std::vector<double> want;
  for (double s : {5.0, 1.0, 3.0}) {  // frame, top left, top right
    want.push_back(0.5 * s / std::sqrt(s * s + 1));
    want.push_back(-0.5 / std::sqrt(s * s + 1));
  }
  want.push_back(0), want.push_back(0);  // bottom left
  want.push_back(0.5 * 1 / std::sqrt(2.0)), want.push_back(-0.5 / std::sqrt(2.0));  // bottom right: s = 1
  // order: frame, top left, top right, bottom left, bottom right
  double n = 0;
  for (double v : want) n += v * v;
  n = std::sqrt(n);
  for (std::size_t j = 0; j < 10; ++j) EXPECT_NEAR(out[j], want[j] / n, 1e-7) << j;
}

// One 1x1 grid is the encoder's own encoding, float for float.
TEST(Pyramid, OneByOneIsTheEncodingItself) {
  const float x[5] = {-1, 2, 3, -4, 5};
  const PixelPosition pos[5] = {};
  Sign e;
  std::vector<float> a(2), b(2);
  e.encode(x, 5, a.data());
  encodePyramid(e, Pyramid::parse("1x1"), x, 5, 1, pos, 4, 4, b.data());
  EXPECT_EQ(a, b);
}
