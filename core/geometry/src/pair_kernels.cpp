// The pair kernel of semloc's FPFH, PFH and PFHRGB: the bins of PCL's pair
// features for one source against a block of targets, vectorized, with PCL's
// own function for the pairs too close to a bin edge to trust the fast path.
//
// Compiled with -O3 -fno-math-errno -fno-trapping-math -ffp-contract=off
// (see core/CMakeLists.txt), like every file of the pair-feature loops: the
// pair loop vectorizes (sqrt without errno), and no multiply-add is fused, so
// the float operations are those PCL performs.
#include <pcl/features/pfh_tools.h>

#include <algorithm>
#include <cmath>

#include "pair_internal.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/pair_features.hpp"
#include "semloc/parallel.hpp"

namespace semloc {

void PointSoA::resize(std::size_t n) {
  for (auto* v : {&x, &y, &z, &nx, &ny, &nz}) v->resize(n);
  for (auto* v : {&r, &g, &b}) v->resize(n);
}

PointSoA surfaceSoA(const FrameCloud& frame, const Normals& normals, double voxel) {
  const std::vector<std::int64_t> idx = surfaceIndices(frame, normals, voxel);
  const Cloud& c = *frame.cloud;
  PointSoA o;
  o.resize(idx.size());
  parallelBlocks(idx.size(), 1 << 14, [&](std::size_t a, std::size_t b) {
    for (std::size_t i = a; i < b; ++i) {
      const auto k = static_cast<std::size_t>(idx[i]);
      const auto& p = c[k];
      const auto& q = normals[k];
      o.x[i] = p.x;
      o.y[i] = p.y;
      o.z[i] = p.z;
      o.nx[i] = q.normal_x;
      o.ny[i] = q.normal_y;
      o.nz[i] = q.normal_z;
      o.r[i] = p.r;
      o.g[i] = p.g;
      o.b[i] = p.b;
    }
  });
  return o;
}

namespace pairdetail {

void Neighbourhood::gather(const PointSoA& s, const std::int32_t* idx, std::size_t m) {
  n = m;
  for (auto* v : {&x, &y, &z, &nx, &ny, &nz})
    if (v->size() < m) v->resize(m);
  for (auto* v : {&r, &g, &b})
    if (v->size() < m) v->resize(m);
  id.assign(idx, idx + m);
  for (std::size_t j = 0; j < m; ++j) {
    const auto i = static_cast<std::size_t>(idx[j]);
    x[j] = s.x[i];
    y[j] = s.y[i];
    z[j] = s.z[i];
    nx[j] = s.nx[i];
    ny[j] = s.ny[i];
    nz[j] = s.nz[i];
    r[j] = s.r[i];
    g[j] = s.g[i];
    b[j] = s.b[i];
  }
}

namespace {

// A polynomial atan on [0, 1] (Abramowitz & Stegun 4.4.49, |error| <= 1e-5);
// with float rounding the angle is within 3e-5 of atan2f's. A pair whose
// approximate angle lies within kAngleMargin (in bins) of an inner bin edge
// takes the exact path.
constexpr float kA1 = 0.9998660f, kA3 = -0.3302995f, kA5 = 0.1801410f, kA7 = -0.0851330f, kA9 = 0.0208351f;
constexpr float kPiF = static_cast<float>(M_PI), kHalfPiF = static_cast<float>(M_PI / 2);
constexpr float kAngleErr = 1e-4f;  // radians, > 3x the bound above
constexpr float kUnitMargin = 2e-5f;  // bins: the float estimate of nr (f + 1) / 2 is within 4e-6
constexpr float kTieMargin = 1e-6f;   // |angle| differences below which acos may round to a tie

thread_local std::uint64_t t_exact_pairs = 0;

struct Source {
  float px, py, pz, nx, ny, nz;
};

/// The branch-free, vectorized part of pairKernel (kept out of line: inlined
/// into the callers' loops it would lose its restrict pointers).
template <bool kSwap>
[[gnu::noinline]] void pairLoop(const Source src, const float* __restrict X, const float* __restrict Y,
                                const float* __restrict Z, const float* __restrict NX, const float* __restrict NY,
                                const float* __restrict NZ, std::size_t m, int nr, std::uint8_t* __restrict o1,
                                std::uint8_t* __restrict o2, std::uint8_t* __restrict o3,
                                std::uint8_t* __restrict st) {
  const float px = src.px, py = src.py, pz = src.pz, nx = src.nx, ny = src.ny, nz = src.nz;
  const float s1 = static_cast<float>(nr) / (2.0f * kPiF);
  const float sh = static_cast<float>(nr) * 0.5f;
  const float d1 = kAngleErr * s1 + 1e-5f;
  const float top = static_cast<float>(nr - 1);
  const float fnr = static_cast<float>(nr);
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t k = j;
    // Eigen's order: a Vector4f dot product is (a0 b0 + a2 b2) + (a1 b1 + a3 b3), a3 b3 = 0
    const float dx = X[j] - px, dy = Y[j] - py, dz = Z[j] - pz;
    const float f4 = std::sqrt((dx * dx + dz * dz) + dy * dy);
    const float mx = NX[j], my = NY[j], mz = NZ[j];
    const float a1 = ((nx * dx + nz * dz) + ny * dy) / f4;
    float ux = nx, uy = ny, uz = nz, tx = mx, ty = my, tz = mz, ex = dx, ey = dy, ez = dz, f3 = a1;
    int risky = 0;
    if constexpr (kSwap) {
      const float a2 = ((mx * dx + mz * dz) + my * dy) / f4;
      const float A1 = std::fabs(a1), A2 = std::fabs(a2);
      // PCL swaps when acos(|a1|) > acos(|a2|): |a1| < |a2|, unless acos rounds both alike
      const bool sw = A1 < A2;
      // acos of |a| > 1 (a normal not quite unit, parallel to the offset) is
      // NaN and PCL's test false: those pairs too go the exact way
      risky = (int(sw) & int(A2 - A1 <= kTieMargin)) | int(A1 > 1.f) | int(A2 > 1.f);
      ux = sw ? mx : nx;
      uy = sw ? my : ny;
      uz = sw ? mz : nz;
      tx = sw ? nx : mx;
      ty = sw ? ny : my;
      tz = sw ? nz : mz;
      ex = sw ? -dx : dx;
      ey = sw ? -dy : dy;
      ez = sw ? -dz : dz;
      f3 = sw ? -a2 : a1;
    }
    // v = e x u / |e x u|, w = u x v (Eigen's cross3)
    float vx = ey * uz - ez * uy, vy = ez * ux - ex * uz, vz = ex * uy - ey * ux;
    const float vn = std::sqrt((vx * vx + vz * vz) + vy * vy);
    vx = vx / vn;
    vy = vy / vn;
    vz = vz / vn;
    const float wx = uy * vz - uz * vy, wy = uz * vx - ux * vz, wz = ux * vy - uy * vx;
    const float f2 = (vx * tx + vz * tz) + vy * ty;
    const float yy = (wx * tx + wz * tz) + wy * ty;
    const float xx = (ux * tx + uz * tz) + uy * ty;
    // f1 = atan2(yy, xx), approximately
    const float ax = std::fabs(xx), ay = std::fabs(yy);
    const float lo = ax < ay ? ax : ay, hi = ax < ay ? ay : ax;
    const float t = lo / hi, t2 = t * t;
    float a = t * (kA1 + t2 * (kA3 + t2 * (kA5 + t2 * (kA7 + t2 * kA9))));
    a = ay > ax ? kHalfPiF - a : a;
    a = xx < 0.f ? kPiF - a : a;
    a = yy < 0.f ? -a : a;
    const float x1 = (a + kPiF) * s1;
    const float x2 = (f2 + 1.0f) * sh;
    const float x3 = (f3 + 1.0f) * sh;
    // bins (trunc of a non-negative value is floor), and closeness to an inner edge
    const float c1 = x1 > 0.f ? x1 : 0.f, c2 = x2 > 0.f ? x2 : 0.f, c3 = x3 > 0.f ? x3 : 0.f;
    const int i1 = static_cast<int>(c1 < fnr ? c1 : fnr), i2 = static_cast<int>(c2 < fnr ? c2 : fnr),
              i3 = static_cast<int>(c3 < fnr ? c3 : fnr);
    const float r1 = static_cast<float>(static_cast<int>(c1 + 0.5f < fnr ? c1 + 0.5f : fnr));
    const float r2 = static_cast<float>(static_cast<int>(c2 + 0.5f < fnr ? c2 + 0.5f : fnr));
    const float r3 = static_cast<float>(static_cast<int>(c3 + 0.5f < fnr ? c3 + 0.5f : fnr));
    // bitwise, not short-circuit: no branch in the loop, so it vectorizes
    const int near1 = int(std::fabs(x1 - r1) < d1) & int(r1 >= 1.f) & int(r1 <= top);
    const int near2 = int(std::fabs(x2 - r2) < kUnitMargin) & int(r2 >= 1.f) & int(r2 <= top);
    const int near3 = int(std::fabs(x3 - r3) < kUnitMargin) & int(r3 >= 1.f) & int(r3 <= top);
    const int invalid = int(f4 == 0.f) | int(vn == 0.f);
    const int exact = risky | near1 | near2 | near3 | int(xx == 0.f) | (int(yy == 0.f) & int(xx < 0.f)) | int(x1 != x1) |
                      int(x2 != x2) | int(x3 != x3);
    o1[k] = static_cast<std::uint8_t>(i1 < nr ? i1 : nr - 1);
    o2[k] = static_cast<std::uint8_t>(i2 < nr ? i2 : nr - 1);
    o3[k] = static_cast<std::uint8_t>(i3 < nr ? i3 : nr - 1);
    st[k] = static_cast<std::uint8_t>(invalid | ((exact & (invalid ^ 1)) << 1));
  }
}

}  // namespace

template <bool kSwap, bool kFloatBins>
void pairKernel(const Neighbourhood& nb, std::size_t si, std::size_t begin, std::size_t end, int nr,
                std::uint8_t* __restrict o1, std::uint8_t* __restrict o2, std::uint8_t* __restrict o3,
                std::uint8_t* __restrict st) {
  const float px = nb.x[si], py = nb.y[si], pz = nb.z[si];
  const float nx = nb.nx[si], ny = nb.ny[si], nz = nb.nz[si];
  const float* X = nb.x.data();
  const float* Y = nb.y.data();
  const float* Z = nb.z.data();
  const float* NX = nb.nx.data();
  const float* NY = nb.ny.data();
  const float* NZ = nb.nz.data();
  const std::size_t m = end - begin;
  pairLoop<kSwap>(Source{px, py, pz, nx, ny, nz}, X + begin, Y + begin, Z + begin, NX + begin, NY + begin,
                  NZ + begin, m, nr, o1, o2, o3, st);
  // the exact path: PCL's own function, PCL's own binning
  const Eigen::Vector4f p1(px, py, pz, 0.f), n1(nx, ny, nz, 0.f);
  const Eigen::Vector4i c1(nb.r[si], nb.g[si], nb.b[si], 0);
  for (std::size_t k = 0; k < m; ++k) {
    if (st[k] != 2) continue;
    ++t_exact_pairs;
    const std::size_t j = begin + k;
    const Eigen::Vector4f p2(X[j], Y[j], Z[j], 0.f), n2(NX[j], NY[j], NZ[j], 0.f);
    float f1, f2, f3, f4;
    bool ok;
    if constexpr (kSwap) {
      ok = pcl::computePairFeatures(p1, n1, p2, n2, f1, f2, f3, f4);
    } else {
      const Eigen::Vector4i c2(nb.r[j], nb.g[j], nb.b[j], 0);
      float f5, f6, f7;
      ok = pcl::computeRGBPairFeatures(p1, n1, c1, p2, n2, c2, f1, f2, f3, f4, f5, f6, f7);
    }
    if (!ok) {
      st[k] = 1;
      continue;
    }
    st[k] = 0;
    o1[k] = static_cast<std::uint8_t>(binAngle(f1, nr));
    o2[k] = static_cast<std::uint8_t>(kFloatBins ? binUnitF(f2, nr) : binUnitD(f2, nr));
    o3[k] = static_cast<std::uint8_t>(kFloatBins ? binUnitF(f3, nr) : binUnitD(f3, nr));
  }
}

template void pairKernel<true, false>(const Neighbourhood&, std::size_t, std::size_t, std::size_t, int,
                                      std::uint8_t* __restrict, std::uint8_t* __restrict, std::uint8_t* __restrict,
                                      std::uint8_t* __restrict);
template void pairKernel<false, true>(const Neighbourhood&, std::size_t, std::size_t, std::size_t, int,
                                      std::uint8_t* __restrict, std::uint8_t* __restrict, std::uint8_t* __restrict,
                                      std::uint8_t* __restrict);

}  // namespace pairdetail

using namespace pairdetail;

std::uint64_t exactPairCount() { return t_exact_pairs; }

namespace {
template <bool kSwap, bool kFloatBins>
void pairBins(const PointSoA& soa, std::int32_t si, const std::int32_t* t, std::size_t m, int nr, std::uint8_t* b1,
              std::uint8_t* b2, std::uint8_t* b3, std::uint8_t* state) {
  Neighbourhood nb;
  std::vector<std::int32_t> ids(t, t + m);
  ids.push_back(si);  // the source, after the targets
  nb.gather(soa, ids.data(), ids.size());
  for (std::size_t a = 0; a < m; a += kBlock) {
    const std::size_t e = std::min(m, a + kBlock);
    pairKernel<kSwap, kFloatBins>(nb, m, a, e, nr, b1 + a, b2 + a, b3 + a, state + a);
  }
}
}  // namespace

void pairBinsPfh(const PointSoA& soa, std::int32_t si, const std::int32_t* t, std::size_t m, int nr,
                 std::uint8_t* b1, std::uint8_t* b2, std::uint8_t* b3, std::uint8_t* state) {
  pairBins<true, false>(soa, si, t, m, nr, b1, b2, b3, state);
}

void pairBinsRgb(const PointSoA& soa, std::int32_t si, const std::int32_t* t, std::size_t m, int nr,
                 std::uint8_t* b1, std::uint8_t* b2, std::uint8_t* b3, std::uint8_t* state) {
  pairBins<false, true>(soa, si, t, m, nr, b1, b2, b3, state);
}

}  // namespace semloc
