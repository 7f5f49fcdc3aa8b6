#include "semloc/feature_support.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "semloc/error.hpp"
#include "semloc/parallel.hpp"

namespace semloc {

namespace {
inline bool finiteNormal(const pcl::Normal& n) {
  return std::isfinite(n.normal_x) && std::isfinite(n.normal_y) && std::isfinite(n.normal_z);
}
}  // namespace

std::vector<std::int64_t> surfaceIndices(const FrameCloud& frame, const Normals& normals, double voxel) {
  const Cloud& c = *frame.cloud;
  if (normals.size() != c.size())
    fail(frame.path, "normals (" + std::to_string(normals.size()) + ") do not match the cloud (" +
                         std::to_string(c.size()) + " points)");
  const std::size_t n = c.size();
  std::vector<char> keep(n, 0);
  constexpr std::size_t kBlock = 1 << 15;
  if (voxel <= 0) {
    parallelBlocks(n, kBlock, [&](std::size_t a, std::size_t b) {
      for (std::size_t i = a; i < b; ++i) keep[i] = pcl::isFinite(c[i]) && finiteNormal(normals[i]);
    });
  } else {
    // One representative per voxel: the point nearest the voxel centre, ties
    // to the lower index. Points are spread over buckets by a hash of their
    // voxel (in index order), each bucket solved on its own.
    constexpr std::size_t kBuckets = 64;
    const double inv = 1.0 / voxel;
    std::vector<std::uint64_t> key(n);
    std::vector<float> d2(n);
    parallelBlocks(n, kBlock, [&](std::size_t a, std::size_t b) {
      for (std::size_t i = a; i < b; ++i) {
        const auto& p = c[i];
        if (!pcl::isFinite(p) || !finiteNormal(normals[i])) {
          d2[i] = -1.f;  // not a surface point
          continue;
        }
        const double fx = std::floor(p.x * inv), fy = std::floor(p.y * inv), fz = std::floor(p.z * inv);
        const float dx = static_cast<float>(p.x - (fx + 0.5) * voxel);
        const float dy = static_cast<float>(p.y - (fy + 0.5) * voxel);
        const float dz = static_cast<float>(p.z - (fz + 0.5) * voxel);
        d2[i] = dx * dx + dy * dy + dz * dz;
        // 21 bits per axis (voxels of 1 cm cover +-10 km)
        const std::uint64_t m = (1u << 21) - 1;
        key[i] = (static_cast<std::uint64_t>(static_cast<std::int64_t>(fx)) & m) |
                 ((static_cast<std::uint64_t>(static_cast<std::int64_t>(fy)) & m) << 21) |
                 ((static_cast<std::uint64_t>(static_cast<std::int64_t>(fz)) & m) << 42);
      }
    });
    auto bucketOf = [&](std::size_t i) { return (key[i] * 0x9E3779B97F4A7C15ull) >> 58; };  // 64 buckets
    std::vector<std::uint32_t> start(kBuckets + 1, 0);
    for (std::size_t i = 0; i < n; ++i)
      if (d2[i] >= 0) ++start[bucketOf(i) + 1];
    for (std::size_t k = 0; k < kBuckets; ++k) start[k + 1] += start[k];
    std::vector<std::uint32_t> order(start.back());
    {
      std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
      for (std::size_t i = 0; i < n; ++i)
        if (d2[i] >= 0) order[fill[bucketOf(i)]++] = static_cast<std::uint32_t>(i);
    }
    parallelFor(kBuckets, [&](std::size_t k) {
      std::unordered_map<std::uint64_t, std::uint32_t> best;  // voxel -> point
      best.reserve(start[k + 1] - start[k]);
      for (std::size_t j = start[k]; j < start[k + 1]; ++j) {
        const std::uint32_t i = order[j];
        auto [it, inserted] = best.emplace(key[i], i);
        if (!inserted && d2[i] < d2[it->second]) it->second = i;  // strict: ties keep the lower index
      }
      for (const auto& [v, i] : best) keep[i] = 1;  // distinct points: no two buckets write one byte
    });
  }
  // the kept indices, ascending
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::size_t> count(blocks + 1, 0);
  parallelFor(blocks, [&](std::size_t k) {
    for (std::size_t i = k * kBlock; i < std::min(n, (k + 1) * kBlock); ++i) count[k + 1] += keep[i] != 0;
  });
  for (std::size_t k = 0; k < blocks; ++k) count[k + 1] += count[k];
  std::vector<std::int64_t> out(count.back());
  parallelFor(blocks, [&](std::size_t k) {
    std::size_t o = count[k];
    for (std::size_t i = k * kBlock; i < std::min(n, (k + 1) * kBlock); ++i)
      if (keep[i]) out[o++] = static_cast<std::int64_t>(i);
  });
  return out;
}

Surface makeSurface(const FrameCloud& frame, const Normals& normals, double voxel, bool build_tree) {
  const Cloud& c = *frame.cloud;
  std::vector<std::int64_t> keep = surfaceIndices(frame, normals, voxel);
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
