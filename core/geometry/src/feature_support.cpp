#include "semloc/feature_support.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "semloc/error.hpp"

namespace semloc {

namespace {
inline bool finiteNormal(const pcl::Normal& n) {
  return std::isfinite(n.normal_x) && std::isfinite(n.normal_y) && std::isfinite(n.normal_z);
}
}  // namespace

Surface makeSurface(const FrameCloud& frame, const Normals& normals, double voxel, bool build_tree) {
  const Cloud& c = *frame.cloud;
  if (normals.size() != c.size())
    fail(frame.path, "normals (" + std::to_string(normals.size()) + ") do not match the cloud (" +
                         std::to_string(c.size()) + " points)");
  std::vector<std::int64_t> keep;
  keep.reserve(c.size());
  if (voxel <= 0) {
    for (std::size_t i = 0; i < c.size(); ++i)
      if (pcl::isFinite(c[i]) && finiteNormal(normals[i])) keep.push_back(static_cast<std::int64_t>(i));
  } else {
    // one representative per voxel: the point nearest the voxel centre
    struct Best {
      std::int64_t idx;
      float d2;
    };
    std::unordered_map<std::uint64_t, std::size_t> slot;  // voxel key -> position in best
    std::vector<Best> best;
    const double inv = 1.0 / voxel;
    auto key = [](std::int64_t i, std::int64_t j, std::int64_t k) {
      // 21 bits per axis (voxels of 1 cm cover +-10 km)
      const std::uint64_t m = (1u << 21) - 1;
      return (static_cast<std::uint64_t>(i) & m) | ((static_cast<std::uint64_t>(j) & m) << 21) |
             ((static_cast<std::uint64_t>(k) & m) << 42);
    };
    for (std::size_t n = 0; n < c.size(); ++n) {
      const auto& p = c[n];
      if (!pcl::isFinite(p) || !finiteNormal(normals[n])) continue;
      const double fx = std::floor(p.x * inv), fy = std::floor(p.y * inv), fz = std::floor(p.z * inv);
      const float dx = static_cast<float>(p.x - (fx + 0.5) * voxel);
      const float dy = static_cast<float>(p.y - (fy + 0.5) * voxel);
      const float dz = static_cast<float>(p.z - (fz + 0.5) * voxel);
      const float d2 = dx * dx + dy * dy + dz * dz;
      const auto k = key(static_cast<std::int64_t>(fx), static_cast<std::int64_t>(fy), static_cast<std::int64_t>(fz));
      auto [it, inserted] = slot.emplace(k, best.size());
      if (inserted)
        best.push_back({static_cast<std::int64_t>(n), d2});
      else if (d2 < best[it->second].d2)  // strict: ties keep the lower index (seen first)
        best[it->second] = {static_cast<std::int64_t>(n), d2};
    }
    for (const auto& b : best) keep.push_back(b.idx);
    std::sort(keep.begin(), keep.end());
  }
  Surface s;
  s.cloud = std::make_shared<Cloud>();
  s.normals = std::make_shared<Normals>();
  s.cloud->reserve(keep.size());
  s.normals->reserve(keep.size());
  for (auto i : keep) {
    s.cloud->push_back(c[static_cast<std::size_t>(i)]);
    s.normals->push_back(normals[static_cast<std::size_t>(i)]);
  }
  s.cloud->is_dense = true;
  s.normals->is_dense = true;
  s.index = std::move(keep);
  if (build_tree && !s.cloud->empty()) {
    s.tree = std::make_shared<pcl::search::KdTree<PointT>>(true);
    s.tree->setInputCloud(s.cloud);
  }
  return s;
}

Cloud::Ptr keypointCloud(const FrameCloud& frame, const KeypointList& kps, const Surface& surface) {
  auto out = std::make_shared<Cloud>();
  out->reserve(kps.size());
  const Cloud& c = *frame.cloud;
  for (std::size_t i = 0; i < kps.size(); ++i) {
    PointT p;
    p.x = kps.xyz[3 * i];
    p.y = kps.xyz[3 * i + 1];
    p.z = kps.xyz[3 * i + 2];
    const auto idx = kps.index[i];
    if (idx >= 0 && static_cast<std::size_t>(idx) < c.size()) {
      p.rgba = c[static_cast<std::size_t>(idx)].rgba;
    } else if (surface.tree) {
      pcl::Indices nn(1);
      std::vector<float> d(1);
      if (surface.tree->nearestKSearch(p, 1, nn, d) > 0) p.rgba = (*surface.cloud)[nn[0]].rgba;
    }
    out->push_back(p);
  }
  out->is_dense = true;
  return out;
}

int surfaceNeighbours(const Surface& s, const PointT& p, double radius, pcl::Indices& nn,
                      std::vector<float>& d2, int max_nn) {
  nn.clear();
  d2.clear();
  if (!s.tree || !pcl::isFinite(p)) return 0;
  return s.tree->radiusSearch(p, radius, nn, d2, max_nn > 0 ? static_cast<unsigned>(max_nn) : 0u);
}

std::shared_ptr<pcl::RangeImagePlanar> makeRangeImage(const FrameCloud& frame) {
  const Cloud& c = *frame.cloud;
  if (c.height < 2)
    fail(frame.path, "a range image needs an organized cloud (got " + std::to_string(c.width) + "x" +
                         std::to_string(c.height) + ")");
  std::vector<float> depth(c.size());
  for (std::size_t i = 0; i < c.size(); ++i)
    depth[i] = pcl::isFinite(c[i]) && c[i].z > 0 ? c[i].z : std::numeric_limits<float>::quiet_NaN();
  auto ri = std::make_shared<pcl::RangeImagePlanar>();
  ri->setDepthImage(depth.data(), static_cast<int>(c.width), static_cast<int>(c.height),
                    static_cast<float>(frame.camera.cx), static_cast<float>(frame.camera.cy),
                    static_cast<float>(frame.camera.fx), static_cast<float>(frame.camera.fy));
  return ri;
}

void prepareRangeImageTables() {
  // The constructor of pcl::RangeImage fills its static lookup tables on first use.
  pcl::RangeImagePlanar ri;
  (void)ri;
}

bool allFinite(const float* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

ParamSpec surfaceVoxelSpec() {
  return {"surface_voxel", 0.01,
          "search surface thinned to one real cloud point per voxel of this edge in metres (bounds the "
          "cost on close-range frames); 0 = PCL-exact, every valid point",
          0.0};
}

ParamSpec minNeighboursSpec() {
  return {"min_neighbours", 5,
          "a descriptor whose support radius holds fewer surface points is not written (counted as dropped)",
          0};
}

ParamSpec backendSpec() {
  return {"backend", "native",
          "native = semloc's own implementation (PCL's descriptors within 1e-5, same dropped keypoints, "
          "faster) | pcl = the PCL estimator"};
}

bool nativeBackend(const Params& p, const std::string& owner) {
  const std::string b = p.str("backend");
  if (b == "native") return true;
  if (b == "pcl") return false;
  throw Error(owner + ": parameter backend must be native or pcl, not '" + b + "'");
}

ParamSpecs concatSpecs(ParamSpecs base, const ParamSpecs& extra) {
  base.insert(base.end(), extra.begin(), extra.end());
  return base;
}

double checkedPositive(const Params& p, const std::string& name, const std::string& owner) {
  const double v = p.num(name);
  if (!(v > 0) || !std::isfinite(v)) throw Error(owner + ": parameter " + name + " must be > 0");
  return v;
}

}  // namespace semloc
