#pragma once
// Ensemble of Shape Functions (Wohlkinger & Vincze 2011), the global 640-bin
// descriptor of pcl::ESFEstimation, made deterministic and NaN-safe.
//
// PCL 1.13's ESFEstimation reseeds rand() from the wall clock on every call
// (so the same frame gives different descriptors, and concurrent calls race
// on rand's global state) and feeds NaN points into its voxel grid. This is
// the same algorithm (a port of pcl/features/impl/esf.hpp: scale to a sphere
// of radius 32 voxels, 3x3x3-dilated 64^3 occupancy grid, `samples` random
// point triples, A3/D3/D2 in/out/mixed histograms + D2 in/out ratio, the same
// weights and L1 normalization), with non-finite points removed first and the
// triples drawn from a std::mt19937_64 seeded by `seed`: no global state.
#include <cstdint>
#include <vector>

#include "semloc/cloud.hpp"

namespace semloc {

inline constexpr int kEsfDim = 640;

struct EsfOptions {
  std::uint64_t seed = 0;
  std::uint32_t samples = 20000;   // point triples (PCL uses 20000)
  std::uint32_t max_tries = 50;    // draws allowed per accepted triple before giving up
};

/// The 640 values (summing to 1) of the cloud's finite points; empty when the
/// cloud has fewer than 3 finite points or no non-degenerate triples (e.g.
/// all points on one line) were found within max_tries * samples draws.
std::vector<float> computeEsf(const Cloud& cloud, const EsfOptions& opt);

}  // namespace semloc
