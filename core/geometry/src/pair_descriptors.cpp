// semloc's own FPFH, PFH and PFHRGB: the numbers of PCL 1.13's estimators,
// computed faster (see semloc/pair_features.hpp for how they stay equal),
// from the bins of the pair kernel (pair_kernels.cpp) over the neighbourhoods
// of a RadiusGrid, summed as PCL sums them (ReplayTable).
//
// Compiled with -O3 -fno-math-errno -fno-trapping-math -ffp-contract=off
// (see core/CMakeLists.txt), like every file of the pair-feature loops: no
// multiply-add is fused, so the float operations are those PCL performs.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>

#include "pair_internal.hpp"
#include "semloc/error.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/pair_features.hpp"
#include "semloc/parallel.hpp"

namespace semloc {

using namespace pairdetail;

namespace {

// PFHRGB's colour bin of the channel ratio c1 / c2, for every pair of bytes.
std::vector<std::uint8_t> colourBins(int nr) {
  std::vector<std::uint8_t> lut(256 * 256);
  for (int a = 0; a < 256; ++a)
    for (int b = 0; b < 256; ++b) {
      float f = (b != 0) ? static_cast<float>(a) / b : 1.0f;
      if (f > 1.0f) f = -1.0f / f;
      lut[static_cast<std::size_t>(a * 256 + b)] = static_cast<std::uint8_t>(binUnitF(f, nr));
    }
  return lut;
}

/// Per-thread scratch of one neighbourhood's pair loops.
struct Scratch {
  std::vector<std::int32_t> idx;
  std::vector<float> d2;
  Neighbourhood nb;
  std::uint8_t b1[kBlock], b2[kBlock], b3[kBlock], st[kBlock];
};

struct Frame {
  PointSoA soa;
  std::unique_ptr<RadiusGrid> grid;
};

Frame prepareFrame(const FeatureInput& in, double radius, double voxel) {
  Frame f;
  f.soa = surfaceSoA(in.frame, in.normals, voxel);
  f.grid = std::make_unique<RadiusGrid>(f.soa.x.data(), f.soa.y.data(), f.soa.z.data(), f.soa.size(), radius);
  return f;
}

constexpr std::size_t kKeypointBlock = 64;

/// Neighbour counts of the keypoints, kept = count >= need.
std::vector<char> keptKeypoints(const FeatureInput& in, const Frame& f, long long min_nn) {
  const std::size_t nk = in.keypoints.size();
  const auto need = static_cast<std::size_t>(std::max<long long>(min_nn, 1));
  std::vector<char> keep(nk, 0);
  parallelBlocks(nk, kKeypointBlock * 8, [&](std::size_t a, std::size_t b) {
    std::vector<std::int32_t> idx;
    std::vector<float> d2;
    for (std::size_t k = a; k < b; ++k) {
      idx.clear();
      d2.clear();
      const float* q = &in.keypoints.xyz[3 * k];
      keep[k] = f.grid->search(q[0], q[1], q[2], idx, d2) >= need;
    }
  });
  return keep;
}

std::vector<std::size_t> keptList(const std::vector<char>& keep, FeatureOutput& out) {
  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < keep.size(); ++k) {
    if (keep[k])
      kept.push_back(k);
    else
      ++out.dropped;
  }
  return kept;
}

/// Appends the descriptors of the kept keypoints (dim floats each, in kept
/// order) to out, dropping non-finite ones.
void appendDescriptors(const std::vector<std::size_t>& kept, const std::vector<float>& values, int dim,
                       FeatureOutput& out) {
  const auto d = static_cast<std::size_t>(dim);
  out.values.reserve(out.values.size() + values.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const float* h = &values[i * d];
    if (!allFinite(h, d)) {
      ++out.dropped;
      continue;
    }
    out.values.insert(out.values.end(), h, h + d);
    out.keypoint.push_back(static_cast<std::int64_t>(kept[i]));
  }
}

/// Keypoint k's neighbourhood, in FLANN's order, gathered into s.nb; its size.
std::size_t keypointNeighbourhood(const FeatureInput& in, const Frame& f, std::size_t k, Scratch& s) {
  s.idx.clear();
  s.d2.clear();
  const float* q = &in.keypoints.xyz[3 * k];
  const std::size_t n = f.grid->search(q[0], q[1], q[2], s.idx, s.d2);
  RadiusGrid::sortFlann(s.idx, s.d2);
  s.nb.gather(f.soa, s.idx.data(), n);
  return n;
}

/// PFH / PFHRGB bins from their pair counts (two interleaved copies): PCL's
/// float sums of 100 / (n (n - 1) / 2) per pair.
template <int kDim>
void replayBins(const std::uint32_t (&cnt)[2][kDim], std::size_t n, ReplayTable& table, float* o) {
  const float incr = 100.0f / static_cast<float>(n * (n - 1) / 2);
  std::uint64_t total[kDim], most = 0;
  for (int k = 0; k < kDim; ++k) most = std::max(most, total[k] = std::uint64_t(cnt[0][k]) + cnt[1][k]);
  table.build(incr, most);
  for (int k = 0; k < kDim; ++k) o[k] = table.at(total[k]);
}


}  // namespace

// ------------------------------------------------------------------ FPFH

FeatureOutput nativeFpfh(const FeatureInput& in, double radius, double voxel, long long min_nn) {
  constexpr int kNr = 11, kDim = 33;
  FeatureOutput out;
  const std::size_t nk = in.keypoints.size();
  if (nk == 0) return out;
  const Frame f = prepareFrame(in, radius, voxel);
  const auto kept = keptList(keptKeypoints(in, f, min_nn), out);
  if (kept.empty()) return out;
  const std::size_t ns = f.soa.size();

  // 1. the surface points some kept keypoint's support reaches
  std::unique_ptr<std::atomic<std::uint8_t>[]> reached(new std::atomic<std::uint8_t>[ns]());
  parallelBlocks(kept.size(), kKeypointBlock * 8, [&](std::size_t a, std::size_t b) {
    std::vector<std::int32_t> idx;
    std::vector<float> d2;
    for (std::size_t i = a; i < b; ++i) {
      idx.clear();
      d2.clear();
      const float* q = &in.keypoints.xyz[3 * kept[i]];
      f.grid->search(q[0], q[1], q[2], idx, d2);
      for (auto j : idx) reached[static_cast<std::size_t>(j)].store(1, std::memory_order_relaxed);
    }
  });
  std::vector<std::int32_t> row(ns, -1), rows;
  for (std::size_t j = 0; j < ns; ++j)
    if (reached[j].load(std::memory_order_relaxed)) {
      row[j] = static_cast<std::int32_t>(rows.size());
      rows.push_back(static_cast<std::int32_t>(j));
    }
  reached.reset();

  // 2. their SPFH (computePointSPFHSignature): pairs with every neighbour but
  // itself; a pair PCL cannot compute (coincident points) counts as f = 0
  const int z1 = binAngle(0.f, kNr), z23 = binUnitD(0.f, kNr);
  std::unique_ptr<float[]> spfh(new float[rows.size() * kDim]);  // every row is written
  parallelBlocks(rows.size(), 256, [&](std::size_t a, std::size_t b) {
    Scratch s;
    ReplayTable table;
    for (std::size_t r = a; r < b; ++r) {
      const std::int32_t p = rows[r];
      s.idx.clear();
      s.d2.clear();
      const std::size_t n = f.grid->search(f.soa.x[p], f.soa.y[p], f.soa.z[p], s.idx, s.d2);
      s.nb.gather(f.soa, s.idx.data(), n);
      std::size_t self = n;
      for (std::size_t j = 0; j < n; ++j)
        if (s.idx[j] == p) self = j;
      if (self == n) fail(in.frame.path, "fpfh: a surface point is not its own neighbour");
      std::uint32_t cnt[3][kNr] = {};
      for (std::size_t a0 = 0; a0 < n; a0 += kBlock) {
        const std::size_t e = std::min(n, a0 + kBlock);
        pairKernel<true, false>(s.nb, self, a0, e, kNr, s.b1, s.b2, s.b3, s.st);
        for (std::size_t k = 0; k < e - a0; ++k) {
          if (a0 + k == self) continue;
          if (s.st[k] == 0) {
            ++cnt[0][s.b1[k]];
            ++cnt[1][s.b2[k]];
            ++cnt[2][s.b3[k]];
          } else {
            ++cnt[0][z1];
            ++cnt[1][z23];
            ++cnt[2][z23];
          }
        }
      }
      const float incr = 100.0f / static_cast<float>(n - 1);
      std::uint32_t most = 0;
      for (auto& c : cnt) most = std::max(most, *std::max_element(c, c + kNr));
      table.build(incr, most);
      float* h = &spfh[r * kDim];
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < kNr; ++k) h[c * kNr + k] = table.at(cnt[c][k]);
    }
  });

  // 3. FPFH at the kept keypoints (weightPointSPFHSignature), neighbours in
  // FLANN's order: distance, then index
  std::vector<float> values(kept.size() * kDim);
  parallelBlocks(kept.size(), kKeypointBlock, [&](std::size_t a, std::size_t b) {
    std::vector<std::int32_t> idx;
    std::vector<float> d2;
    for (std::size_t i = a; i < b; ++i) {
      idx.clear();
      d2.clear();
      const float* q = &in.keypoints.xyz[3 * kept[i]];
      f.grid->search(q[0], q[1], q[2], idx, d2);
      RadiusGrid::sortFlann(idx, d2);
      float acc[kDim] = {};
      double sum[kDim] = {};
      for (std::size_t j = 0; j < idx.size(); ++j) {
        if (d2[j] == 0) continue;
        const float w = 1.0f / d2[j];
        const float* h = &spfh[static_cast<std::size_t>(row[static_cast<std::size_t>(idx[j])]) * kDim];
        for (int k = 0; k < kDim; ++k) {
          const float v = h[k] * w;
          acc[k] += v;
          sum[k] += v;
        }
      }
      float* o = &values[i * kDim];
      for (int c = 0; c < 3; ++c) {
        double s = 0;
        for (int k = 0; k < kNr; ++k) s += sum[c * kNr + k];
        if (s != 0) s = 100.0 / s;
        for (int k = 0; k < kNr; ++k) o[c * kNr + k] = static_cast<float>(acc[c * kNr + k] * s);
      }
    }
  });
  appendDescriptors(kept, values, kDim, out);
  return out;
}

// ------------------------------------------------------------------ PFH

FeatureOutput nativePfh(const FeatureInput& in, double radius, double voxel, long long min_nn) {
  constexpr int kNr = 5, kDim = 125;
  const int zero = binAngle(0.f, kNr) + kNr * binUnitD(0.f, kNr) + kNr * kNr * binUnitD(0.f, kNr);
  FeatureOutput out;
  if (in.keypoints.size() == 0) return out;
  const Frame f = prepareFrame(in, radius, voxel);
  const auto kept = keptList(keptKeypoints(in, f, min_nn), out);
  std::vector<float> values(kept.size() * kDim);
  parallelBlocks(kept.size(), 16, [&](std::size_t a, std::size_t b) {
    Scratch s;
    ReplayTable table;
    for (std::size_t i = a; i < b; ++i) {
      const std::size_t n = keypointNeighbourhood(in, f, kept[i], s);
      // computePointPFHSignature: pairs (i, j < i), i the first point. PFH's
      // computePairFeatures ignores pcl::computePairFeatures' failure: such a
      // pair counts with f = 0
      std::uint32_t cnt[2][kDim] = {};
      for (std::size_t p = 1; p < n; ++p)
        for (std::size_t a0 = 0; a0 < p; a0 += kBlock) {
          const std::size_t e = std::min(p, a0 + kBlock);
          pairKernel<true, false>(s.nb, p, a0, e, kNr, s.b1, s.b2, s.b3, s.st);
          for (std::size_t k = 0; k < e - a0; ++k)
            ++cnt[k & 1][s.st[k] == 0 ? s.b1[k] + kNr * s.b2[k] + kNr * kNr * s.b3[k] : zero];
        }
      replayBins<kDim>(cnt, n, table, &values[i * kDim]);
    }
  });
  appendDescriptors(kept, values, kDim, out);
  return out;
}

// ------------------------------------------------------------------ PFHRGB

namespace {

/// PFHRGB's colour bins for the pairs of one neighbourhood.
struct ColourCodes {
  const std::uint8_t* lut;
  int code(const Neighbourhood& nb, std::size_t i, std::size_t j) const {
    constexpr int kNr = 5;
    return 125 + lut[std::size_t(nb.r[i]) * 256 + nb.r[j]] + kNr * lut[std::size_t(nb.g[i]) * 256 + nb.g[j]] +
           kNr * kNr * lut[std::size_t(nb.b[i]) * 256 + nb.b[j]];
  }
};

/// The colour bin of the last pair PCL's PFHRGB loop computes successfully
/// for keypoint k (its loop: i, then j, over the neighbours in FLANN's order),
/// else of the keypoints before it; -1 when there is none.
int lastValidColour(const FeatureInput& in, const Frame& f, const ColourCodes& cc, std::size_t k) {
  Scratch s;
  for (std::size_t kk = k; kk-- > 0;) {
    const std::size_t n = keypointNeighbourhood(in, f, kk, s);
    for (std::size_t p = n; p-- > 0;)
      for (std::size_t e = n; e > 0;) {
        const std::size_t a0 = e > kBlock ? e - kBlock : 0;
        pairKernel<false, true>(s.nb, p, a0, e, 5, s.b1, s.b2, s.b3, s.st);
        for (std::size_t j = e; j-- > a0;)
          if (j != p && s.st[j - a0] == 0) return cc.code(s.nb, p, j);
        e = a0;
      }
  }
  return -1;
}

}  // namespace

FeatureOutput nativePfhrgb(const FeatureInput& in, double radius, double voxel, long long min_nn) {
  constexpr int kNr = 5, kGeo = 125, kDim = 250;
  FeatureOutput out;
  if (in.keypoints.size() == 0) return out;
  const Frame f = prepareFrame(in, radius, voxel);
  const auto kept = keptList(keptKeypoints(in, f, min_nn), out);
  static const std::vector<std::uint8_t> lut = colourBins(kNr);
  const ColourCodes cc{lut.data()};
  // PFHRGB's computeRGBPairFeatures ignores pcl::computeRGBPairFeatures'
  // failure: such a pair counts with zero geometry and the colour ratios its
  // working tuple still holds, those of the last pair that succeeded.
  const int zero_geo = binAngle(0.f, kNr) + kNr * binUnitF(0.f, kNr) + kNr * kNr * binUnitF(0.f, kNr);
  const int zero_colour = kGeo + binUnitF(0.f, kNr) * (1 + kNr + kNr * kNr);  // PCL's tuple starts at 0
  std::vector<float> values(kept.size() * kDim);
  parallelBlocks(kept.size(), 16, [&](std::size_t a, std::size_t b) {
    Scratch s;
    ReplayTable table;
    for (std::size_t i = a; i < b; ++i) {
      const std::size_t n = keypointNeighbourhood(in, f, kept[i], s);
      // computePointPFHRGBSignature: every ordered pair (i, j), i != j
      std::uint32_t cnt[2][kDim] = {};
      const std::uint8_t* R = s.nb.r.data();
      const std::uint8_t* G = s.nb.g.data();
      const std::uint8_t* B = s.nb.b.data();
      int last = -1;               // colour bin of the last pair that succeeded
      std::uint32_t pending = 0;   // failed pairs before any success in this keypoint
      for (std::size_t p = 0; p < n; ++p) {
        const std::uint8_t* lr = &lut[std::size_t(R[p]) * 256];
        const std::uint8_t* lg = &lut[std::size_t(G[p]) * 256];
        const std::uint8_t* lb = &lut[std::size_t(B[p]) * 256];
        for (std::size_t a0 = 0; a0 < n; a0 += kBlock) {
          const std::size_t e = std::min(n, a0 + kBlock);
          pairKernel<false, true>(s.nb, p, a0, e, kNr, s.b1, s.b2, s.b3, s.st);
          for (std::size_t k = 0; k < e - a0; ++k) {
            const std::size_t j = a0 + k;
            if (j == p) continue;
            auto* c = cnt[k & 1];
            if (s.st[k] == 0) {
              last = kGeo + lr[R[j]] + kNr * lg[G[j]] + kNr * kNr * lb[B[j]];
              ++c[s.b1[k] + kNr * s.b2[k] + kNr * kNr * s.b3[k]];
              ++c[last];
            } else {
              ++c[zero_geo];
              if (last >= 0)
                ++c[last];
              else
                ++pending;
            }
          }
        }
      }
      if (pending) {
        // as one PCL estimator over every keypoint in order would have it
        const int prev = lastValidColour(in, f, cc, kept[i]);
        cnt[0][prev >= 0 ? prev : zero_colour] += pending;
      }
      replayBins<kDim>(cnt, n, table, &values[i * kDim]);
    }
  });
  appendDescriptors(kept, values, kDim, out);
  return out;
}

}  // namespace semloc
