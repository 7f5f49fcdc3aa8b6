#pragma once
// Pieces shared by the detector and feature plug-ins (core/plugins/): the
// search surface of local features, the keypoint cloud handed to PCL, the
// range image of an organized frame, and the parameter specs they share.
#include <pcl/range_image/range_image_planar.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <memory>
#include <vector>

#include "semloc/cloud.hpp"
#include "semloc/error.hpp"
#include "semloc/parallel.hpp"
#include "semloc/params.hpp"
#include "semloc/plugins.hpp"

namespace semloc {

/// The search surface of a local feature: the frame's points that have a
/// finite position AND a finite normal (PCL's pair features turn a NaN normal
/// into an out-of-range histogram index), optionally thinned to one real
/// point per voxel of edge `voxel` (the point nearest the voxel centre; ties
/// go to the lower cloud index). voxel <= 0 keeps every such point.
/// build_tree = false leaves tree null (semloc's own features search a grid).
struct Surface {
  Cloud::Ptr cloud;
  Normals::Ptr normals;              // normals[i] belongs to cloud[i]
  std::vector<std::int64_t> index;   // index of cloud[i] in the frame cloud
  pcl::search::KdTree<PointT>::Ptr tree;  // over cloud (sorted results); null when empty
  bool empty() const { return !cloud || cloud->empty(); }
};
Surface makeSurface(const FrameCloud& frame, const Normals& normals, double voxel, bool build_tree = true);
/// The frame indices of makeSurface's points (ascending), computed in parallel.
std::vector<std::int64_t> surfaceIndices(const FrameCloud& frame, const Normals& normals, double voxel);

/// The keypoints as PCL points: their xyz, with the colour of the frame point
/// they index (or of the nearest surface point when the index is -1).
Cloud::Ptr keypointCloud(const FrameCloud& frame, const KeypointList& kps, const Surface& surface);

/// Number of surface points within `radius` of p (searching at most max_nn
/// when max_nn > 0); fills nn (sorted by distance).
int surfaceNeighbours(const Surface& s, const PointT& p, double radius, pcl::Indices& nn,
                      std::vector<float>& d2, int max_nn = 0);

/// A planar range image pixel-aligned with the organized cloud: pixel (x, y)
/// of the image is point y*width+x of the cloud, its depth the point's z,
/// back-projected with the frame's intrinsics. Throws for unorganized clouds.
std::shared_ptr<pcl::RangeImagePlanar> makeRangeImage(const FrameCloud& frame);
/// Build pcl::RangeImage's static lookup tables (they are created lazily and
/// racily by the first range image): call from prepare().
void prepareRangeImageTables();

bool allFinite(const float* v, std::size_t n);

/// Shared parameter specs.
ParamSpec surfaceVoxelSpec();     // "surface_voxel", 0.01
ParamSpec minNeighboursSpec();    // "min_neighbours", 5
ParamSpec backendSpec();          // "backend", "native" (| "pcl"): features semloc also implements
/// p.str("backend") == "native"; false for "pcl"; semloc::Error naming `owner` otherwise.
bool nativeBackend(const Params& p, const std::string& owner);
/// Appends `extra` to `base`.
ParamSpecs concatSpecs(ParamSpecs base, const ParamSpecs& extra);

/// p.num(name), or semloc::Error naming `owner` unless it is finite and > 0.
double checkedPositive(const Params& p, const std::string& name, const std::string& owner);

/// Runs a PCL local-feature estimator (FPFH, PFH, PFHRGB, SHOT, SHOT-colour:
/// anything with the pcl::FeatureFromNormals interface) at the keypoints over
/// the frame's search surface. Keypoints with fewer than min_neighbours
/// surface points within radius, and descriptors with a non-finite value, are
/// not written but counted in dropped. `values(sig)` gives the dim floats of a
/// descriptor. `make()` returns an estimator with its own options set; it is
/// configured here (input, indices, surface, normals, search, radius).
///
/// One frame uses every core: the neighbour counts run in parallel, and the
/// kept keypoints are cut into at most kFeatureChunks consecutive chunks (cut
/// by their number alone), each computed by its own estimator in parallel over
/// the shared, read-only surface and kd-tree, and joined in order. A
/// descriptor depends only on its keypoint and the surface, never on the
/// chunk, so the output is the same whatever the chunks and threads.
inline constexpr std::size_t kFeatureChunks = 8;
inline constexpr std::size_t kFeatureMinChunk = 256;

template <class MakeEstimator, class Signature, class Values>
FeatureOutput computeLocalFeature(const MakeEstimator& make, const FeatureInput& in, int dim, double radius,
                                  double voxel, long long min_neighbours, Values values) {
  FeatureOutput out;
  if (in.keypoints.size() == 0) return out;
  const Surface s = makeSurface(in.frame, in.normals, voxel);
  auto kp = keypointCloud(in.frame, in.keypoints, s);
  const long long need = std::max<long long>(min_neighbours, 1);
  std::vector<char> keep(kp->size(), 0);
  parallelBlocks(kp->size(), 512, [&](std::size_t a, std::size_t b) {
    pcl::Indices nn;
    std::vector<float> d2;
    for (std::size_t i = a; i < b; ++i) keep[i] = surfaceNeighbours(s, (*kp)[i], radius, nn, d2) >= need;
  });
  pcl::Indices idx;
  for (std::size_t i = 0; i < kp->size(); ++i) {
    if (keep[i])
      idx.push_back(static_cast<pcl::index_t>(i));
    else
      ++out.dropped;
  }
  if (idx.empty()) return out;
  const std::size_t chunk =
      std::max(kFeatureMinChunk, (idx.size() + kFeatureChunks - 1) / kFeatureChunks);
  const std::size_t nchunks = (idx.size() + chunk - 1) / chunk;
  std::vector<pcl::PointCloud<Signature>> part(nchunks);
  parallelFor(nchunks, [&](std::size_t c) {
    auto est = make();
    auto ci = std::make_shared<pcl::Indices>(idx.begin() + c * chunk,
                                             idx.begin() + std::min(idx.size(), (c + 1) * chunk));
    est.setInputCloud(kp);
    est.setIndices(ci);
    est.setSearchSurface(s.cloud);
    est.setInputNormals(s.normals);
    est.setSearchMethod(s.tree);  // built over s.cloud: the estimators only search it
    est.setRadiusSearch(radius);
    est.compute(part[c]);
    if (part[c].size() != ci->size())
      fail(in.frame.path, "feature estimator returned " + std::to_string(part[c].size()) + " descriptors for " +
                              std::to_string(ci->size()) + " keypoints");
  });
  out.values.reserve(idx.size() * static_cast<std::size_t>(dim));
  for (std::size_t c = 0; c < nchunks; ++c)
    for (std::size_t k = 0; k < part[c].size(); ++k) {
      const float* h = values(part[c][k]);
      if (!allFinite(h, static_cast<std::size_t>(dim))) {
        ++out.dropped;
        continue;
      }
      out.values.insert(out.values.end(), h, h + dim);
      out.keypoint.push_back(static_cast<std::int64_t>(idx[c * chunk + k]));
    }
  return out;
}

}  // namespace semloc
