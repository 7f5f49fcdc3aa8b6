#pragma once
// semloc's own PFH-family descriptors (FPFH, PFH, PFHRGB): the same numbers as
// PCL 1.13's FPFHEstimation, PFHEstimation and PFHRGBEstimation, computed
// faster. What makes them equal and what makes them fast:
//
// - Radius neighbours come from a uniform grid over the search surface
//   (RadiusGrid), tested with the squared distance exactly as FLANN computes
//   it ((dx^2 + dy^2) + dz^2 in float, kept when < float(r^2)) and, where the
//   order matters, sorted as FLANN sorts them (by distance, then index).
// - The pair features of one source point against all its targets run as one
//   branch-free loop over structure-of-arrays (vectorized by the compiler),
//   with the operations of pcl::computePairFeatures in Eigen's order. Only
//   the histogram bin is needed, never atan2's value: a cheap polynomial
//   atan2 gives the bin unless the angle lies within its error bound of a bin
//   edge; such pairs, and the rare ties of PCL's acos comparison, are
//   recomputed by PCL's own pcl::computePairFeatures. Every bin equals PCL's.
// - PCL adds a constant to a float bin once per pair; replaySum gives the same
//   float for a count without the loop (it skips along each binade).
// - FPFH's SPFH is computed once per surface point that some keypoint's
//   support reaches; every stage of a frame runs in parallel blocks.
//
// The tests (tests/core/geometry/pair_features_test.cpp) compare each step
// with PCL, and whole descriptors within 1e-5 (the only difference allowed is
// the order of FPFH's double normalization sum, below one float ulp).
#include <cstdint>
#include <vector>

#include "semloc/cloud.hpp"
#include "semloc/plugins.hpp"

namespace semloc {

/// Surface points in structure-of-arrays form (positions, normals, colour).
struct PointSoA {
  std::vector<float> x, y, z, nx, ny, nz;
  std::vector<std::uint8_t> r, g, b;
  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
};

/// makeSurface's points (the same ones, in the same order), straight into
/// structure-of-arrays form, in parallel.
PointSoA surfaceSoA(const FrameCloud& frame, const Normals& normals, double voxel);

/// Exact radius search over points (FLANN's arithmetic and order, see above).
/// Points are bucketed by (x, y) columns of edge ~radius, sorted by z inside a
/// column; a query scans the 3 x 3 columns around it within the z slab.
class RadiusGrid {
 public:
  /// Copies what it needs of the points' positions.
  RadiusGrid(const float* x, const float* y, const float* z, std::size_t n, double radius);
  /// Appends to idx / d2 the points within the radius of q (unsorted);
  /// returns how many it appended.
  std::size_t search(float qx, float qy, float qz, std::vector<std::int32_t>& idx, std::vector<float>& d2) const;
  /// Sorts a search result as FLANN does: by squared distance, then index.
  static void sortFlann(std::vector<std::int32_t>& idx, std::vector<float>& d2);
  float radiusSquared() const { return r2_; }

 private:
  std::size_t column(double x, double y) const;
  float r2_;
  double cell_, x0_, y0_, zr_;
  std::size_t nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> start_;  // nx*ny + 1 offsets into order_
  std::vector<std::int32_t> order_;   // point indices, by column then z
  std::vector<float> sx_, sy_, sz_;   // position of order_[i]
};

/// The floats PCL's loop `s = 0; repeat count times: s += incr` ends with,
/// for every count up to kmax, as a few arithmetic runs: inside one binade of
/// s, once s was reached by a step from the same binade, every step whose
/// exact sum stays below the binade's top adds the same multiple of its ulp
/// (ties round to even, and an even start stays even).
class ReplayTable {
 public:
  void build(float incr, std::uint64_t kmax);
  float at(std::uint64_t count) const;  // count <= kmax

 private:
  struct Run {
    std::uint64_t k0;  // counts k0, k0 + 1, ... give s0 + (k - k0) inc
    double s0, inc;
  };
  std::vector<Run> runs_;
};

/// ReplayTable's value for one count.
float replaySum(float incr, std::uint64_t count);

/// Bin kernels of the pair features, exposed for the tests. nr is the number
/// of subdivisions (FPFH 11, PFH and PFHRGB 5). For source point s (index si
/// in soa) against targets t[0..m) of soa, writes per target the bins of f1,
/// f2, f3 and a state: 0 valid, 1 invalid (pcl::computePairFeatures returns
/// false: coincident points or a normal parallel to their offset).
///   pfhStyle: pcl::computePairFeatures and PFH's binning (double floor);
///   rgbStyle: pcl::computeRGBPairFeatures' geometry and PFHRGB's binning.
void pairBinsPfh(const PointSoA& soa, std::int32_t si, const std::int32_t* t, std::size_t m, int nr,
                 std::uint8_t* b1, std::uint8_t* b2, std::uint8_t* b3, std::uint8_t* state);
void pairBinsRgb(const PointSoA& soa, std::int32_t si, const std::int32_t* t, std::size_t m, int nr,
                 std::uint8_t* b1, std::uint8_t* b2, std::uint8_t* b3, std::uint8_t* state);

/// How many pairs took the exact (PCL) path in this thread, for the tests.
std::uint64_t exactPairCount();

/// The descriptors, as FeatureOutput (keypoints with fewer than
/// max(min_neighbours, 1) surface points within radius are dropped; surface:
/// as makeSurface, thinned by voxel when > 0).
FeatureOutput nativeFpfh(const FeatureInput& in, double radius, double voxel, long long min_neighbours);
FeatureOutput nativePfh(const FeatureInput& in, double radius, double voxel, long long min_neighbours);
FeatureOutput nativePfhrgb(const FeatureInput& in, double radius, double voxel, long long min_neighbours);

}  // namespace semloc
