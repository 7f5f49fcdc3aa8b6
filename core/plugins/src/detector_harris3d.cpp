// Detector "harris3d": the HARRIS response of pcl::HarrisKeypoint3D (the
// normals' covariance in a sphere), PCL's numbers computed in parallel with
// TBB (one frame on its own uses every core; inside a batch stage's frame task
// the loops nest in the same pool), with PCL's non-maximum suppression and no
// refinement, so every keypoint is a real cloud point. The response is
// evaluated on the frame thinned to one real point per surface_voxel.
//
// Why not pcl::HarrisKeypoint3D itself: it rebuilds the kd-tree it is given
// (Keypoint::initCompute), and run with OpenMP on every core for one frame
// it took 0.65-0.88 s on office1 where this takes 0.51 s (2 threads,
// tools/bench-localize; 1 thread: 0.90 s), OpenMP threads spinning against
// TBB's. The
// arithmetic below is PCL 1.13's, in the same order (calculateNormalCovar's
// SSE lanes are plain float sums in neighbour order; responseHarris's
// expression verbatim), on the kd-tree search's neighbours in its sorted order (RadiusGrid): the keypoints and
// responses are PCL's bit for bit (tests/core/plugins/detectors_test.cpp).
#include <pcl/common/point_tests.h>
#include <pcl/search/kdtree.h>

#include <cmath>

#include "semloc/error.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/normals.hpp"
#include "semloc/pair_features.hpp"
#include "semloc/parallel.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace {

/// pcl::HarrisKeypoint3D::responseHarris at surface point i (0 when the
/// covariance has zero trace), with calculateNormalCovar inlined.
/// The neighbours are the kd-tree's (FLANN's distances, sorted by distance
/// then index) from RadiusGrid, which is FLANN's search without its per-query
/// OpenMP region (measured: ~11% of a live office1 frame in libgomp).
float harrisResponse(const Surface& s, const RadiusGrid& g, std::size_t i, std::vector<std::int32_t>& nn,
                     std::vector<float>& d2) {
  const PointT& p = (*s.cloud)[i];
  if (!pcl::isFinite(p)) return 0.f;
  nn.clear();
  d2.clear();
  g.search(p.x, p.y, p.z, nn, d2);
  RadiusGrid::sortFlann(nn, d2);
  // lanes of PCL's two SSE accumulators: xx xy xz (h) and yx yy yz (h), and zz
  float xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  unsigned count = 0;
  for (const auto k : nn) {
    const pcl::Normal& n = (*s.normals)[static_cast<std::size_t>(k)];
    if (!std::isfinite(n.normal_x)) continue;
    xx = xx + n.normal_x * n.normal_x;
    xy = xy + n.normal_y * n.normal_x;
    xz = xz + n.normal_z * n.normal_x;
    yy = yy + n.normal_y * n.normal_y;
    yz = yz + n.normal_z * n.normal_y;
    zz += n.normal_z * n.normal_z;
    ++count;
  }
  float covar[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  if (count > 0) {
    const float c = float(count);
    covar[0] = xx / c;
    covar[1] = xy / c;
    covar[2] = xz / c;
    covar[5] = yy / c;
    covar[6] = yz / c;
    covar[7] = zz / float(count);
  }
  const float trace = covar[0] + covar[5] + covar[7];
  if (trace == 0) return 0.f;
  const float det = covar [0] * covar [5] * covar [7] + 2.0f * covar [1] * covar [2] * covar [6]
                  - covar [2] * covar [2] * covar [5]
                  - covar [1] * covar [1] * covar [7]
                  - covar [6] * covar [6] * covar [0];
  return 0.04f + det - 0.04f * trace * trace;
}

class Harris3dDetector final : public Detector {
 public:
  explicit Harris3dDetector(const Params& p)
      : params_(p),
        radius_(checkedPositive(p, "radius", "detector harris3d")),
        voxel_(p.num("surface_voxel")),
        threshold_(p.num("threshold")),
        nonmax_(p.flag("non_max_suppression")) {}

  KeypointList detect(const FrameCloud& frame) const override {
    KeypointList out;
    const Cloud& c = *frame.cloud;
    if (countFinite(c) == 0) return out;
    const auto normals = computeNormals(frame, params_);
    // the response is computed at every point of the (thinned) surface: real
    // cloud points with a finite normal, one per voxel
    const Surface s = makeSurface(frame, *normals, voxel_, false);
    if (s.empty()) return out;
    const std::size_t n = s.cloud->size();
    const float radius = static_cast<float>(radius_), threshold = static_cast<float>(threshold_);
    // PCL searched a kd-tree with the float radius: FLANN keeps d^2 < float(double(radius)^2)
    const RadiusGrid grid = [&] {
      std::vector<float> x(n), y(n), z(n);
      for (std::size_t i = 0; i < n; ++i) {
        x[i] = (*s.cloud)[i].x;
        y[i] = (*s.cloud)[i].y;
        z[i] = (*s.cloud)[i].z;
      }
      return RadiusGrid(x.data(), y.data(), z.data(), n, static_cast<double>(radius));
    }();
    std::vector<float> response(n);
    parallelBlocks(n, 512, [&](std::size_t a, std::size_t b) {
      std::vector<std::int32_t> nn;
      std::vector<float> d2;
      for (std::size_t i = a; i < b; ++i) response[i] = harrisResponse(s, grid, i, nn, d2);
    });
    // PCL's non-maximum suppression: over threshold and no neighbour within
    // radius with a strictly larger response
    std::vector<unsigned char> keep(n, 0);
    if (nonmax_) {
      parallelBlocks(n, 512, [&](std::size_t a, std::size_t b) {
        std::vector<std::int32_t> nn;
        std::vector<float> d2;
        for (std::size_t i = a; i < b; ++i) {
          if (!std::isfinite(response[i]) || response[i] < threshold) continue;
          const PointT& p = (*s.cloud)[i];
          nn.clear();
          d2.clear();
          grid.search(p.x, p.y, p.z, nn, d2);  // any order: the test is "some neighbour is larger"
          bool is_max = true;
          for (const auto k : nn)
            if (response[i] < response[static_cast<std::size_t>(k)]) {
              is_max = false;
              break;
            }
          keep[i] = is_max;
        }
      });
    } else {
      // without non-maximum suppression PCL returns every point; keep the ones over threshold
      for (std::size_t i = 0; i < n; ++i) keep[i] = std::isfinite(response[i]) && response[i] >= threshold;
    }
    for (std::size_t k = 0; k < n; ++k) {  // ascending surface index
      if (!keep[k]) continue;
      const auto i = static_cast<std::size_t>(s.index[k]);
      if (!pcl::isFinite(c[i])) continue;
      out.xyz.insert(out.xyz.end(), {c[i].x, c[i].y, c[i].z});
      out.index.push_back(static_cast<std::int64_t>(i));
      out.response.push_back(response[k]);
    }
    return out;
  }

 private:
  Params params_;
  double radius_, voxel_, threshold_;
  bool nonmax_;
};

ParamSpecs harrisSpecs() {
  return concatSpecs(
      {{"radius", 0.03,
        "radius in metres of the sphere whose normals enter the covariance, and of the non-maximum "
        "suppression (0.03: about 1000-1500 keypoints on 640x480 Kinect room views 2-5 m away, a few "
        "dozen on close-range table-top views)"},
       {"threshold", 0.01, "minimum Harris response of a keypoint"},
       {"surface_voxel", 0.01,
        "the response is computed at one real cloud point per voxel of this edge in metres (bounds the cost on "
        "close-range frames); 0 = at every valid point"},
       {"non_max_suppression", true, "keep only local maxima of the response within radius"}},
      normalParamSpecs());
}

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Detector, {"harris3d",
                           "Harris 3D (pcl::HarrisKeypoint3D's HARRIS response, computed in parallel) on the "
                           "frame's normals, non-maximum suppression, keypoints are cloud points",
                           semloc::harrisSpecs(),
                           [](const semloc::Params& p) -> std::unique_ptr<semloc::Detector> {
                             return std::make_unique<semloc::Harris3dDetector>(p);
                           }})
