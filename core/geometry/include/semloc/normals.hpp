#pragma once
// Surface normals of a frame, computed once per frame by describe (and by the
// detectors that need them, e.g. harris3d) and handed to every feature.
#include "semloc/cloud.hpp"
#include "semloc/params.hpp"

namespace semloc {

/// Parameters of computeNormals (all named normal_*, so they never clash
/// with a feature's or detector's own parameters):
///   normal_method            "auto" | "integral" | "radius"   (auto: integral
///                            image on organized clouds, radius search otherwise)
///   normal_integral          integral-image estimator: "covariance" |
///                            "average_3d_gradient" | "average_depth_change" | "simple_3d_gradient"
///   normal_smoothing         integral image: normal smoothing size (pixels)
///   normal_max_depth_change  integral image: max depth change factor (m)
///   normal_radius            radius search: neighbourhood radius (m)
///   normal_backend           radius search: "native" (nativeRadiusNormals) |
///                            "pcl" (pcl::NormalEstimationOMP, one thread);
///                            the same normals, bit for bit
ParamSpecs normalParamSpecs();

/// Check the values of resolved normal parameters before any frame is read
/// (semloc::Error "normals: ..." naming the parameter).
void checkNormalParams(const Params& p);

/// One normal per cloud point, organized like the cloud (same width/height),
/// NaN where undefined (NaN point, image border, depth discontinuity, too few
/// neighbours). Normals point towards the sensor (origin). Parallel inside the
/// frame and deterministic. `p` must hold every normalParamSpecs() name (extra
/// names are ignored). Throws semloc::Error naming the frame on bad parameters.
/// The result is memoized in the frame (FrameCloud::normals_memo): asking
/// again with the same normal_* values returns the same object.
std::shared_ptr<const Normals> computeNormals(const FrameCloud& f, const Params& p);

/// semloc's radius normals (core/geometry/src/radius_normals.cpp): for every
/// point of `c`, what pcl::NormalEstimation gives with a sorted
/// pcl::search::KdTree of this radius over the finite points of `c` and
/// viewpoint (0, 0, 0): the same normal and curvature bit for bit, NaN where
/// PCL leaves NaN (non-finite point, fewer than 3 neighbours). `out` is
/// resized and organized like `c`. Parallel inside the cloud, deterministic.
void nativeRadiusNormals(const Cloud& c, double radius, Normals& out);

}  // namespace semloc
