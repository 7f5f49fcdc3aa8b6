// semloc's radius normals (normal_method=radius, normal_backend=native): the
// numbers of pcl::NormalEstimation with a sorted pcl::search::KdTree of radius
// r over the cloud's finite points, viewpoint (0, 0, 0), bit for bit, in
// parallel inside the frame.
//
// What makes them equal:
// - the neighbours are FLANN's: RadiusGrid (semloc/pair_features.hpp) keeps
//   the points whose float squared distance ((dx^2 + dy^2) + dz^2, query minus
//   point) is below float(r^2), and sortFlann orders them as FLANN's sorted
//   radius search does (by distance, then index; the grid's indices are the
//   finite points in cloud order, as KdTreeFLANN's index mapping);
// - each point then goes through PCL's own inline functions in PCL's order:
//   fewer than 3 neighbours -> NaN, else pcl::computeMeanAndCovarianceMatrix
//   (float, the neighbours in that order), pcl::solvePlaneParameters
//   (pcl::eigen33) and pcl::flipNormalTowardsViewpoint.
// What makes them fast: no kd-tree (a z-sorted column grid, one vectorized
// distance loop per query), every block of points in parallel with buffers
// kept per thread, so no allocation per point.
//
// Compiled like radius_grid.cpp (core/CMakeLists.txt): -O3, no fused
// multiply-add, so the float operations are PCL's.
#include <pcl/common/centroid.h>
#include <pcl/features/feature.h>
#include <pcl/features/normal_3d.h>

#include <cmath>
#include <limits>

#include "semloc/normals.hpp"
#include "semloc/pair_features.hpp"
#include "semloc/parallel.hpp"

namespace semloc {

void nativeRadiusNormals(const Cloud& c, double radius, Normals& out) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  pcl::Normal undefined;
  undefined.normal_x = undefined.normal_y = undefined.normal_z = undefined.curvature = nan;
  out.points.assign(c.size(), undefined);
  out.width = c.width;
  out.height = c.height;
  out.is_dense = false;
  // the finite points, in cloud order (KdTreeFLANN's index mapping)
  std::vector<std::int32_t> finite;
  finite.reserve(c.size());
  for (std::size_t i = 0; i < c.size(); ++i)
    if (pcl::isFinite(c[i])) finite.push_back(static_cast<std::int32_t>(i));
  const std::size_t n = finite.size();
  if (n == 0) return;
  std::vector<float> x(n), y(n), z(n);
  parallelBlocks(n, 1 << 15, [&](std::size_t a, std::size_t b) {
    for (std::size_t k = a; k < b; ++k) {
      const auto& p = c[static_cast<std::size_t>(finite[k])];
      x[k] = p.x;
      y[k] = p.y;
      z[k] = p.z;
    }
  });
  const RadiusGrid grid(x.data(), y.data(), z.data(), n, radius);
  parallelBlocks(n, 2048, [&](std::size_t a, std::size_t b) {
    // per-thread buffers: grown once, reused by every point and every frame
    thread_local std::vector<std::int32_t> nn;
    thread_local std::vector<float> d2;
    thread_local pcl::Indices indices;
    EIGEN_ALIGN16 Eigen::Matrix3f covariance;
    Eigen::Vector4f centroid;
    for (std::size_t k = a; k < b; ++k) {
      nn.clear();
      d2.clear();
      if (grid.search(x[k], y[k], z[k], nn, d2) < 3) continue;  // NormalEstimation::computePointNormal: NaN
      RadiusGrid::sortFlann(nn, d2);
      indices.resize(nn.size());
      for (std::size_t j = 0; j < nn.size(); ++j) indices[j] = finite[static_cast<std::size_t>(nn[j])];
      if (pcl::computeMeanAndCovarianceMatrix(c, indices, covariance, centroid) == 0) continue;
      auto& o = out[static_cast<std::size_t>(finite[k])];
      pcl::solvePlaneParameters(covariance, o.normal_x, o.normal_y, o.normal_z, o.curvature);
      pcl::flipNormalTowardsViewpoint(c[static_cast<std::size_t>(finite[k])], 0.f, 0.f, 0.f, o.normal_x, o.normal_y,
                                      o.normal_z);
    }
  });
}

}  // namespace semloc
