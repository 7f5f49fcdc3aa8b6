#include "semloc/normals.hpp"

#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <limits>
#include <memory>

#include "semloc/error.hpp"
#include "semloc/parallel.hpp"
#include "semloc/spare.hpp"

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
      {"normal_backend", "native",
       "normals, radius search: native = semloc's own (pcl::NormalEstimation's normals bit for bit, parallel "
       "inside the frame) | pcl = pcl::NormalEstimationOMP with one thread"},
  };
}

namespace {

/// `out` all NaN, of `c`'s size and shape, with a default header.
void fillNan(Normals& out, const Cloud& c) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  pcl::Normal n;
  n.normal_x = n.normal_y = n.normal_z = n.curvature = nan;
  out.points.assign(c.size(), n);
  out.header = {};
  out.sensor_origin_ = Eigen::Vector4f::Zero();
  out.sensor_orientation_ = Eigen::Quaternionf::Identity();
  out.width = c.width;
  out.height = c.height;
  out.is_dense = false;
}

Normals::Ptr nanNormals(const Cloud& c) {
  auto out = std::make_shared<Normals>();
  fillNan(*out, c);
  return out;
}

using IINE = pcl::IntegralImageNormalEstimation<PointT, pcl::Normal>;

/// PCL's estimator, kept per thread from frame to frame so that its integral
/// images (22 MB at 640x480, resized only to grow) keep their pages: fresh
/// ones are mmapped, so page-faulted anew, on every frame. It is handed the
/// frame's cloud without owning it (it reads the cloud only inside
/// setInputCloud and compute, and a frame's next call sets the new cloud
/// first), so a kept estimator does not keep the frame's cloud alive.
using KeptEstimator = IINE;

/// The estimator for a frame of w x h: the thread's kept one when its frame
/// had the same size (PCL's IntegralImage2D keeps its old width when the new
/// frame is smaller), else a fresh one kept from now on.
KeptEstimator& keptEstimator(unsigned w, unsigned h) {
  struct Kept {
    unsigned w = 0, h = 0;
    std::unique_ptr<KeptEstimator> ne;
  };
  thread_local Kept k;
  if (!k.ne || k.w != w || k.h != h) {
    k.ne = std::make_unique<KeptEstimator>();
    k.w = w;
    k.h = h;
  }
  return *k.ne;
}

/// All-NaN normals for `c` in this thread's previous integral-image normals
/// when nobody holds them any more (their pages are reused), else new ones.
Normals::Ptr keptNanNormals(const Cloud& c) {
  thread_local Normals::Ptr spare;
  auto out = reuseSpare(spare);
  fillNan(*out, c);
  return out;
}

/// PCL's covariance-matrix integral-image normals, its pixel loop run in
/// parallel. The distance map and the integral images come from PCL itself
/// (a compute() on one pixel builds both); then every pixel goes through the
/// estimator's own public computePointNormal, with the rectangle PCL's
/// computeFeatureFull would set for it, pixels grouped by rectangle so the
/// estimator is only read while the groups run. The normals are PCL's bit for
/// bit (tests/core/geometry/normals_test.cpp). False when the frame is too
/// small for the border: the caller then runs PCL's loop.
bool covarianceNormalsInParallel(const Cloud& c, IINE& ne, float smoothing, Normals& out) {
  const unsigned w = c.width, h = c.height;
  const auto border = static_cast<unsigned>(static_cast<int>(smoothing));  // computeFeatureFull's
  if (h <= 2 * border + 1 || w <= 2 * border + 1) return false;
  // PCL's distance map (and a first normal: the integral images)
  std::size_t first = 0;
  while (first < c.size() && !pcl::isFinite(c[first])) ++first;
  if (first == c.size()) return true;  // no point: all NaN
  ne.setIndices(std::make_shared<pcl::Indices>(1, static_cast<pcl::index_t>(first)));
  Normals one;
  ne.compute(one);
  const float* dist = ne.getDistanceMap();
  if (!dist) return false;
  // computeFeatureFull, BORDER_POLICY_IGNORE, no depth-dependent smoothing:
  // interior pixels with a finite depth and min(distance, smoothing) > 2 get
  // the rectangle int(that) squared; every other pixel stays NaN
  constexpr int kMaxRect = 64;
  std::vector<std::vector<std::uint32_t>> group(kMaxRect + 1);
  bool any = false;
  for (unsigned ri = border; ri < h - border; ++ri)
    for (unsigned ci = border; ci < w - border; ++ci) {
      const std::size_t i = std::size_t(ri) * w + ci;
      if (!std::isfinite(c[i].z)) continue;
      const float sm = std::min(dist[i], smoothing);
      if (!(sm > 2.0f)) continue;
      const int r = static_cast<int>(sm);
      if (r > kMaxRect) return false;
      group[static_cast<std::size_t>(r)].push_back(static_cast<std::uint32_t>(i));
      any = true;
    }
  if (!any) return true;
  // the integral images are built by the first computePointNormal: do it here, serially
  for (int r = 0; r <= kMaxRect; ++r)
    if (!group[static_cast<std::size_t>(r)].empty()) {
      const auto i = group[static_cast<std::size_t>(r)][0];
      ne.setRectSize(r, r);
      ne.computePointNormal(static_cast<int>(i % w), static_cast<int>(i / w), i, out[i]);
      break;
    }
  for (int r = 0; r <= kMaxRect; ++r) {
    const auto& g = group[static_cast<std::size_t>(r)];
    if (g.empty()) continue;
    ne.setRectSize(r, r);  // then only read by computePointNormal
    parallelBlocks(g.size(), 4096, [&](std::size_t a, std::size_t b) {
      for (std::size_t k = a; k < b; ++k) {
        const auto i = g[k];
        ne.computePointNormal(static_cast<int>(i % w), static_cast<int>(i / w), i, out[i]);
      }
    });
  }
  return true;
}

Normals::Ptr integralNormals(const FrameCloud& f, const Params& p) {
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
  auto out = keptNanNormals(c);
  if (countFinite(c) == 0) return out;
  KeptEstimator& ne = keptEstimator(c.width, c.height);
  ne.setNormalEstimationMethod(method);
  ne.setNormalSmoothingSize(static_cast<float>(smoothing));
  ne.setMaxDepthChangeFactor(static_cast<float>(depth_change));
  ne.setInputCloud(Cloud::ConstPtr(Cloud::ConstPtr(), &c));  // not owned: see KeptEstimator
  if (method != IINE::COVARIANCE_MATRIX || !covarianceNormalsInParallel(c, ne, static_cast<float>(smoothing), *out)) {
    IINE plain;  // PCL's own loop
    plain.setNormalEstimationMethod(method);
    plain.setNormalSmoothingSize(static_cast<float>(smoothing));
    plain.setMaxDepthChangeFactor(static_cast<float>(depth_change));
    plain.setInputCloud(f.cloud);
    plain.compute(*out);
  }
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

/// "native" unless the parameters say otherwise (recipes recorded before
/// normal_backend existed hold no such key: they were computed by PCL, whose
/// normals the native ones equal)
std::string normalBackend(const Params& p) {
  return p.json().contains("normal_backend") ? p.str("normal_backend") : "native";
}

Normals::Ptr radiusNormals(const FrameCloud& f, const Params& p) {
  const double r = p.num("normal_radius");
  if (!(r > 0)) fail(f.path, "normal_radius must be > 0");
  const std::string backend = normalBackend(p);
  if (backend != "native" && backend != "pcl") fail(f.path, "normal_backend must be native or pcl, not '" + backend + "'");
  const Cloud& c = *f.cloud;
  if (backend == "native") {
    auto out = std::make_shared<Normals>();
    nativeRadiusNormals(c, r, *out);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (auto& n : out->points)  // the pcl path's rule: a normal is fully finite or all NaN
      if (!std::isfinite(n.normal_x) || !std::isfinite(n.normal_y) || !std::isfinite(n.normal_z))
        n.normal_x = n.normal_y = n.normal_z = n.curvature = nan;
    return out;
  }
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

void checkNormalParams(const Params& p) {
  const std::string method = p.str("normal_method");
  if (method != "auto" && method != "integral" && method != "radius")
    throw Error("normals: normal_method must be auto, integral or radius, not '" + method + "'");
  const std::string m = p.str("normal_integral");
  if (m != "covariance" && m != "average_3d_gradient" && m != "average_depth_change" && m != "simple_3d_gradient")
    throw Error("normals: normal_integral must be covariance, average_3d_gradient, average_depth_change or "
                "simple_3d_gradient, not '" + m + "'");
  const std::string backend = normalBackend(p);
  if (backend != "native" && backend != "pcl")
    throw Error("normals: normal_backend must be native or pcl, not '" + backend + "'");
  for (const char* key : {"normal_smoothing", "normal_max_depth_change", "normal_radius"})
    if (!(p.num(key) > 0) || !std::isfinite(p.num(key)))
      throw Error(std::string("normals: ") + key + " must be a finite number > 0");
}

namespace {
Normals::Ptr normalsOf(const FrameCloud& f, const Params& p) {
  const std::string method = p.str("normal_method");
  if (method == "integral") return integralNormals(f, p);
  if (method == "radius") return radiusNormals(f, p);
  if (method == "auto") return f.cloud->height > 1 ? integralNormals(f, p) : radiusNormals(f, p);
  fail(f.path, "normal_method must be auto, integral or radius, not '" + method + "'");
}
}  // namespace

std::shared_ptr<const Normals> computeNormals(const FrameCloud& f, const Params& p) {
  if (!f.cloud) fail(f.path, "no cloud loaded");
  Json key = Json::object();
  for (const auto& s : normalParamSpecs())
    if (p.json().contains(s.name) || s.name != "normal_backend") key[s.name] = p.json().at(s.name);
  const std::string k = key.dump();
  if (!f.normals_memo) return normalsOf(f, p);
  std::lock_guard<std::mutex> lock(f.normals_memo->m);  // one frame's normals are computed once
  if (f.normals_memo->normals && f.normals_memo->key == k) return f.normals_memo->normals;
  std::shared_ptr<const Normals> n = normalsOf(f, p);
  f.normals_memo->key = k;
  f.normals_memo->normals = n;
  return n;
}

}  // namespace semloc
