#pragma once
// The spatial pyramid of an encoding (Lazebnik, Schmid, Ponce, "Beyond Bags
// of Features: Spatial Pyramid Matching for Recognizing Natural Scene
// Categories", CVPR 2006): the image is cut into grids of cells, every cell's
// descriptors are encoded on their own and the cells' encodings, weighted by
// their grid's level, are concatenated. docs/encoders.md#spatial-pyramid.
//
// SPEC (encode --pyramid):
//   none                      no pyramid (the frame's one encoding)
//   spm                       1x1,2x2,1x3
//   COLSxROWS[,COLSxROWS...]  explicit grids, e.g. 1x1,2x2 or 1x3 (1 column, 3 horizontal bands)
//   ...+depth                 every cell split further by the keypoint's depth at kDefaultDepthEdges
//   ...+depth=E1,E2,...       ... at these edges (metres, increasing, > 0)
//
// Cell order in the vector: grid by grid as given; in a grid row by row from
// the top, column by column from the left; in a cell depth band by band from
// the nearest; each cell one block of the encoder's dim().
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "semloc/cloud.hpp"
#include "semloc/plugins.hpp"

namespace semloc {

/// Depth edges of `+depth` without `=`: near < 2 m <= middle < 4 m <= far.
inline const std::vector<double> kDefaultDepthEdges = {2.0, 4.0};

struct PyramidGrid {
  int cols = 1, rows = 1;
};

/// Where a keypoint is in its frame: its position in pixels (continuous:
/// pixel c covers [c, c+1), so a pixel's centre is c + 0.5) and its depth z
/// (metres, the camera's optical axis).
struct PixelPosition {
  double col = 0, row = 0, depth = 0;
};

class Pyramid {
 public:
  /// Throws semloc::Error naming "--pyramid" and what is wrong.
  static Pyramid parse(const std::string& spec);
  bool none() const { return grids_.empty(); }
  /// The canonical SPEC ("none", or the grids and depth edges as parse reads them).
  std::string str() const;
  const std::vector<PyramidGrid>& grids() const { return grids_; }
  const std::vector<double>& depthEdges() const { return edges_; }
  /// Cells in all: sum over the grids of cols x rows, times the depth bands.
  std::size_t cells() const;
  /// One weight per grid, summing to 1: Lazebnik's level weights, level of a
  /// grid l = floor(log2(max(cols, rows))), L the largest level; weight
  /// 1/2^L for level 0, 1/2^(L-l+1) for level l >= 1; then divided by their sum
  /// (dyadic grids 2^l x 2^l for l = 0..L already sum to 1). spm: 1/3 each.
  std::vector<double> weights() const;
  /// The cell, 0..cells()-1, of position p in grid g of a width x height frame
  /// (positions outside the frame go to the nearest border cell).
  std::size_t cellOf(std::size_t g, const PixelPosition& p, int width, int height) const;

 private:
  std::vector<PyramidGrid> grids_;
  std::vector<double> edges_;
};

/// The position of a keypoint: for an organized-cloud point (index >= 0) its
/// pixel, column index % width and row index / width (centre: + 0.5), and its
/// z; for another point (index -1) the projection of xyz by the camera
/// (col = fx x/z + cx + 0.5, row = fy y/z + cy + 0.5). Throws Error (without a
/// file: the caller adds it) when index is beyond width x height, or a
/// projected point is not in front of the camera (z <= 0 or not finite).
PixelPosition keypointPosition(const float* xyz, std::int64_t index, const Camera& camera);

/// Encodes one frame's descriptors (`rows` of `dim` floats) with the pyramid:
/// out[0, pyramid.cells() x encoder.dim()). pos[i] is descriptor i's position.
///   encoder.nonNegative() (bow, soft: L1 histograms): cell block = the
///     encoder's histogram of the cell's descriptors x (cell's descriptors /
///     frame's descriptors) x the grid's weight, so each grid's cells sum to its
///     weight and the vector to 1 (zeros for an empty frame);
///   signed encoders (vlad, fisher): cell block = the encoder's (normalized)
///     encoding of the cell x the grid's weight; then the whole vector divided
///     by its L2 norm (when not 0).
/// A cell's descriptors keep their order in the frame. No pyramid (none()):
/// the encoder's encoding of all rows.
void encodePyramid(const Encoder& encoder, const Pyramid& pyramid, const float* x, std::size_t rows,
                   std::size_t dim, const PixelPosition* pos, int width, int height, float* out);

}  // namespace semloc
