#include "semloc/normals.hpp"

#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <limits>

#include "semloc/error.hpp"

namespace semloc {

ParamSpecs normalParamSpecs() {
  return {
      {"normal_method", "auto",
       "normals: auto (integral image on organized clouds, radius search otherwise) | integral | radius"},
      {"normal_integral", "covariance",
       "normals, integral image estimator: covariance | average_3d_gradient | average_depth_change | "
       "simple_3d_gradient"},
      {"normal_smoothing", 10.0, "normals, integral image: normal smoothing size in pixels"},
      {"normal_max_depth_change", 0.02, "normals, integral image: max depth change factor in metres"},
      {"normal_radius", 0.03, "normals, radius search: neighbourhood radius in metres"},
  };
}

namespace {

Normals::Ptr nanNormals(const Cloud& c) {
  auto out = std::make_shared<Normals>();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  pcl::Normal n;
  n.normal_x = n.normal_y = n.normal_z = n.curvature = nan;
  out->points.assign(c.size(), n);
  out->width = c.width;
  out->height = c.height;
  out->is_dense = false;
  return out;
}

Normals::Ptr integralNormals(const FrameCloud& f, const Params& p) {
  using IINE = pcl::IntegralImageNormalEstimation<PointT, pcl::Normal>;
  const std::string m = p.str("normal_integral");
  IINE::NormalEstimationMethod method;
  if (m == "covariance")
    method = IINE::COVARIANCE_MATRIX;
  else if (m == "average_3d_gradient")
    method = IINE::AVERAGE_3D_GRADIENT;
  else if (m == "average_depth_change")
    method = IINE::AVERAGE_DEPTH_CHANGE;
  else if (m == "simple_3d_gradient")
    method = IINE::SIMPLE_3D_GRADIENT;
  else
    fail(f.path, "normal_integral must be covariance, average_3d_gradient, average_depth_change or "
                 "simple_3d_gradient, not '" + m + "'");
  const double smoothing = p.num("normal_smoothing");
  const double depth_change = p.num("normal_max_depth_change");
  if (!(smoothing > 0)) fail(f.path, "normal_smoothing must be > 0");
  if (!(depth_change > 0)) fail(f.path, "normal_max_depth_change must be > 0");
  const Cloud& c = *f.cloud;
  if (c.height < 2 || c.width < 2)
    fail(f.path, "integral-image normals need an organized cloud (got " + std::to_string(c.width) + "x" +
                     std::to_string(c.height) + ")");
  auto out = nanNormals(c);
  if (countFinite(c) == 0) return out;
  IINE ne;
  ne.setNormalEstimationMethod(method);
  ne.setNormalSmoothingSize(static_cast<float>(smoothing));
  ne.setMaxDepthChangeFactor(static_cast<float>(depth_change));
  ne.setInputCloud(f.cloud);
  ne.compute(*out);
  // The estimator leaves NaN on borders and where the depth changes; make the
  // "undefined" convention strict: a normal is either fully finite or all NaN.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < out->size(); ++i) {
    auto& n = (*out)[i];
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.normal_y) || !std::isfinite(n.normal_z) ||
        !pcl::isFinite(c[i]))
      n.normal_x = n.normal_y = n.normal_z = n.curvature = nan;
  }
  out->width = c.width;
  out->height = c.height;
  out->is_dense = false;
  return out;
}

Normals::Ptr radiusNormals(const FrameCloud& f, const Params& p) {
  const double r = p.num("normal_radius");
  if (!(r > 0)) fail(f.path, "normal_radius must be > 0");
  const Cloud& c = *f.cloud;
  auto out = nanNormals(c);
  auto idx = std::make_shared<pcl::Indices>();
  idx->reserve(c.size());
  for (std::size_t i = 0; i < c.size(); ++i)
    if (pcl::isFinite(c[i])) idx->push_back(static_cast<pcl::index_t>(i));
  if (idx->empty()) return out;
  pcl::NormalEstimationOMP<PointT, pcl::Normal> ne(1);
  ne.setInputCloud(f.cloud);
  ne.setIndices(idx);
  ne.setSearchMethod(std::make_shared<pcl::search::KdTree<PointT>>());
  ne.setRadiusSearch(r);
  ne.setViewPoint(0.f, 0.f, 0.f);
  Normals dense;
  ne.compute(dense);
  for (std::size_t k = 0; k < idx->size(); ++k) {
    const auto& n = dense[k];
    if (std::isfinite(n.normal_x) && std::isfinite(n.normal_y) && std::isfinite(n.normal_z))
      (*out)[static_cast<std::size_t>((*idx)[k])] = n;
  }
  return out;
}

}  // namespace

Normals::Ptr computeNormals(const FrameCloud& f, const Params& p) {
  if (!f.cloud) fail(f.path, "no cloud loaded");
  const std::string method = p.str("normal_method");
  if (method == "integral") return integralNormals(f, p);
  if (method == "radius") return radiusNormals(f, p);
  if (method == "auto") return f.cloud->height > 1 ? integralNormals(f, p) : radiusNormals(f, p);
  fail(f.path, "normal_method must be auto, integral or radius, not '" + method + "'");
}

}  // namespace semloc
