#pragma once
// Shared by the pair-feature files of core/geometry (not a public header):
// PCL's binning, a keypoint's gathered neighbourhood, and the pair kernel
// (pair_kernels.cpp) whose bins the descriptors (pair_descriptors.cpp) count.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "semloc/pair_features.hpp"

namespace semloc::pairdetail {

constexpr float kDPi = 1.0f / (2.0f * static_cast<float>(M_PI));  // PCL's d_pi_

inline int clampBin(int h, int nr) { return h < 0 ? 0 : (h >= nr ? nr - 1 : h); }
// PCL's binning, literally: f1 (all three), f2/f3 of PFH and FPFH (double
// floor), f2/f3 of PFHRGB (through a float).
inline int binAngle(float f1, int nr) {
  return clampBin(static_cast<int>(std::floor(nr * ((f1 + M_PI) * kDPi))), nr);
}
inline int binUnitD(float f, int nr) { return clampBin(static_cast<int>(std::floor(nr * ((f + 1.0) * 0.5))), nr); }
inline int binUnitF(float f, int nr) {
  const float v = nr * ((f + 1.0) * 0.5);
  return clampBin(static_cast<int>(std::floor(v)), nr);
}

/// The points of one neighbourhood (or of a source and its targets), gathered
/// from a PointSoA in the order of idx.
struct Neighbourhood {
  std::vector<float> x, y, z, nx, ny, nz;
  std::vector<std::uint8_t> r, g, b;
  std::vector<std::int32_t> id;
  std::size_t n = 0;
  void gather(const PointSoA& s, const std::int32_t* idx, std::size_t m);
};

inline constexpr std::size_t kBlock = 64;  // pair outputs per kernel call

/// Bins of the pairs (source nb[si], target nb[j]) for j in [begin, end), into
/// out[j - begin]. kSwap: pcl::computePairFeatures (PFH, FPFH: the source is
/// whichever point's normal is more parallel to the offset); otherwise
/// pcl::computeRGBPairFeatures' geometry (always nb[si]). kFloatBins: f2/f3
/// binned through a float (PFHRGB). state: 0 valid, 1 invalid. Instantiated
/// in pair_kernels.cpp for <true, false> (PFH, FPFH) and <false, true> (PFHRGB).
template <bool kSwap, bool kFloatBins>
void pairKernel(const Neighbourhood& nb, std::size_t si, std::size_t begin, std::size_t end, int nr,
                std::uint8_t* __restrict o1, std::uint8_t* __restrict o2, std::uint8_t* __restrict o3,
                std::uint8_t* __restrict st);

}  // namespace semloc::pairdetail
