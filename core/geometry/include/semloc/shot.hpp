#pragma once
// semloc's own SHOT (352) and Color-SHOT (1344): the numbers of PCL 1.13's
// SHOTEstimation / SHOTColorEstimation with their default local reference
// frame (SHOTLocalReferenceFrameEstimation, same radius), computed faster.
//
// What keeps them equal: every operation that decides a bin (the frame's
// covariance, eigen solve and sign votes, the neighbour's coordinates in the
// frame, the cosine bin, the radius shell, the octant) is PCL's own arithmetic
// on the same types (Eigen float / double, the same expressions), over the
// same neighbours in the same order (RadiusGrid = FLANN's exact radius search,
// sorted as FLANN sorts where the order decides: the frame's even sign votes).
// The colour of every surface point is converted to CIELab once per frame
// (PCL converts it once per neighbour, same function).
// What makes them fast: one radius search per keypoint shared by the frame
// and the descriptor (PCL searches twice through a kd-tree and sorts both
// results; here the neighbours stay in the grid's order, sorted only for an
// even vote, so a bin's float sum may differ from PCL's by rounding), atan2
// and acos by a polynomial within 1e-14 of libm's (they only weigh votes),
// no allocation per keypoint, and every keypoint of a frame in parallel blocks.
//
// Tests: tests/core/geometry/shot_test.cpp (frame alone, whole descriptors,
// against PCL on a real Kinect frame).
#include <cstdint>

#include "semloc/cloud.hpp"
#include "semloc/pair_features.hpp"
#include "semloc/plugins.hpp"

namespace semloc {

/// SHOT's local reference frame of the point c from its neighbours idx[0..n)
/// of soa (FLANN order: by squared distance d2, then index), support radius
/// `radius`: rows x, y, z in rf[0..3), rf[3..6), rf[6..9). Returns false
/// (rf all NaN) where PCL's fails: fewer than 5 neighbours distinct from c,
/// or a non-finite eigen decomposition.
bool shotReferenceFrame(const PointSoA& soa, const float c[3], const std::int32_t* idx, const float* d2,
                        std::size_t n, double radius, float rf[9]);

/// The atan2 (y, x not both 0) and acos (|c| <= 1) of the descriptor, for the tests.
double shotAtan2(double y, double x);
double shotAcos(double c);

/// The descriptors, as FeatureOutput: keypoints with fewer than
/// max(min_neighbours, 1) surface points within radius are dropped, and so
/// are those PCL leaves NaN (the frame fails, fewer than 5 neighbours, an
/// empty histogram). Surface: as makeSurface, thinned by voxel when > 0.
FeatureOutput nativeShot(const FeatureInput& in, double radius, double voxel, long long min_neighbours);
FeatureOutput nativeShotColor(const FeatureInput& in, double radius, double voxel, long long min_neighbours);

}  // namespace semloc
