// semloc's own FPFH, PFH and PFHRGB: the numbers of PCL 1.13's estimators,
// computed faster (see semloc/pair_features.hpp for how they stay equal).
//
// This file is compiled with -O3 -fno-math-errno -ffp-contract=off (see
// core/CMakeLists.txt): the pair loops vectorize (sqrt without errno), and no
// multiply-add is fused, so the float operations are those PCL performs.
#include "semloc/pair_features.hpp"

#include <pcl/features/pfh_tools.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "semloc/error.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/parallel.hpp"

namespace semloc {

void PointSoA::resize(std::size_t n) {
  for (auto* v : {&x, &y, &z, &nx, &ny, &nz}) v->resize(n);
  for (auto* v : {&r, &g, &b}) v->resize(n);
}

// ------------------------------------------------------------------ grid

namespace {
constexpr std::size_t kMaxColumns = 2048;  // per axis; farther points share the edge columns
}

RadiusGrid::RadiusGrid(const float* x, const float* y, const float* z, std::size_t n, double radius)
    : r2_(static_cast<float>(radius * radius)) {
  // A point FLANN keeps (float distance^2 < float(r^2)) is within r (1 + 1e-6)
  // of the query on each axis: columns of edge 1.001 r never miss one.
  cell_ = radius * 1.001;
  zr_ = cell_;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (std::size_t i = 0; i < n; ++i) {
    xmin = std::min<double>(xmin, x[i]);
    xmax = std::max<double>(xmax, x[i]);
    ymin = std::min<double>(ymin, y[i]);
    ymax = std::max<double>(ymax, y[i]);
  }
  if (n == 0) xmin = xmax = ymin = ymax = 0;
  x0_ = xmin;
  y0_ = ymin;
  nx_ = std::min<std::size_t>(kMaxColumns, static_cast<std::size_t>((xmax - xmin) / cell_) + 1);
  ny_ = std::min<std::size_t>(kMaxColumns, static_cast<std::size_t>((ymax - ymin) / cell_) + 1);
  std::vector<std::uint32_t> col(n);
  start_.assign(nx_ * ny_ + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    col[i] = static_cast<std::uint32_t>(column(x[i], y[i]));
    ++start_[col[i] + 1];
  }
  for (std::size_t c = 0; c < nx_ * ny_; ++c) start_[c + 1] += start_[c];
  order_.resize(n);
  {
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order_[fill[col[i]]++] = static_cast<std::int32_t>(i);
  }
  parallelFor(
      nx_ * ny_,
      [&](std::size_t c) {
        std::sort(order_.begin() + start_[c], order_.begin() + start_[c + 1],
                  [&](std::int32_t a, std::int32_t b) { return z[a] < z[b] || (z[a] == z[b] && a < b); });
      },
      64);
  sx_.resize(n);
  sy_.resize(n);
  sz_.resize(n);
  parallelBlocks(n, 1 << 14, [&](std::size_t a, std::size_t b) {
    for (std::size_t i = a; i < b; ++i) {
      sx_[i] = x[order_[i]];
      sy_[i] = y[order_[i]];
      sz_[i] = z[order_[i]];
    }
  });
}

std::size_t RadiusGrid::column(double x, double y) const {
  // clamping is 1-Lipschitz: two points one column apart stay at most one apart
  const double fx = std::floor((x - x0_) / cell_), fy = std::floor((y - y0_) / cell_);
  const auto cx = static_cast<std::size_t>(std::clamp(fx, 0.0, double(nx_ - 1)));
  const auto cy = static_cast<std::size_t>(std::clamp(fy, 0.0, double(ny_ - 1)));
  return cx * ny_ + cy;
}

std::size_t RadiusGrid::search(float qx, float qy, float qz, std::vector<std::int32_t>& idx,
                               std::vector<float>& d2) const {
  if (order_.empty() || !std::isfinite(qx) || !std::isfinite(qy) || !std::isfinite(qz)) return 0;
  const std::size_t before = idx.size();
  const double fx = std::floor((double(qx) - x0_) / cell_), fy = std::floor((double(qy) - y0_) / cell_);
  const double hx = double(nx_ - 1), hy = double(ny_ - 1);
  const auto x_lo = static_cast<std::size_t>(std::clamp(fx - 1, 0.0, hx));
  const auto x_hi = static_cast<std::size_t>(std::clamp(fx + 1, 0.0, hx));
  const auto y_lo = static_cast<std::size_t>(std::clamp(fy - 1, 0.0, hy));
  const auto y_hi = static_cast<std::size_t>(std::clamp(fy + 1, 0.0, hy));
  const float zlo = static_cast<float>(double(qz) - zr_), zhi = static_cast<float>(double(qz) + zr_);
  const float r2 = r2_;
  std::size_t lo[9], hi[9], runs = 0, total = 0;
  for (std::size_t cx = x_lo; cx <= x_hi; ++cx)
    for (std::size_t cy = y_lo; cy <= y_hi; ++cy) {
      const std::size_t c = cx * ny_ + cy;
      const float* zb = sz_.data() + start_[c];
      const float* ze = sz_.data() + start_[c + 1];
      const float* a = std::lower_bound(zb, ze, zlo);
      const float* b = std::upper_bound(a, ze, zhi);
      lo[runs] = static_cast<std::size_t>(a - sz_.data());
      hi[runs] = static_cast<std::size_t>(b - sz_.data());
      total += hi[runs] - lo[runs];
      ++runs;
    }
  idx.resize(before + total);
  d2.resize(before + total);
  std::int32_t* __restrict oi = idx.data();
  float* __restrict od = d2.data();
  std::size_t n = before;
  for (std::size_t r = 0; r < runs; ++r)
    for (std::size_t p = lo[r]; p < hi[r]; ++p) {
      // FLANN's L2_Simple: ((0 + dx*dx) + dy*dy) + dz*dz, query minus point
      const float dx = qx - sx_[p], dy = qy - sy_[p], dz = qz - sz_[p];
      float d = dx * dx;
      d += dy * dy;
      d += dz * dz;
      oi[n] = order_[p];
      od[n] = d;
      n += d < r2;
    }
  idx.resize(n);
  d2.resize(n);
  return n - before;
}

void RadiusGrid::sortFlann(std::vector<std::int32_t>& idx, std::vector<float>& d2) {
  // (distance, index) packed into one key: distances are >= 0, so their bits order them
  thread_local std::vector<std::uint64_t> key;
  key.resize(idx.size());
  for (std::size_t i = 0; i < idx.size(); ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, &d2[i], 4);
    key[i] = (std::uint64_t(bits) << 32) | std::uint32_t(idx[i]);
  }
  std::sort(key.begin(), key.end());
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const auto bits = static_cast<std::uint32_t>(key[i] >> 32);
    std::memcpy(&d2[i], &bits, 4);
    idx[i] = static_cast<std::int32_t>(key[i] & 0xffffffffu);
  }
}

// ------------------------------------------------------------------ replay

void ReplayTable::build(float c, std::uint64_t kmax) {
  runs_.clear();
  runs_.push_back({0, 0.0, 0.0});
  float s = 0.f;
  std::uint64_t k = 0;
  while (k < kmax) {
    const float t = s + c;
    ++k;
    if (t == s) {  // stalled: every further count gives s
      runs_.push_back({k, double(s), 0.0});
      return;
    }
    int es = 0, et = 0;
    std::frexp(s, &es);
    std::frexp(t, &et);
    const bool same = s != 0.f && es == et;
    s = t;
    runs_.push_back({k, double(s), 0.0});
    if (!same || k == kmax) continue;
    const double top = std::ldexp(1.0, et);
    const double inc = double(s + c) - double(s);
    const double room = top - double(c) - double(s);  // exact: all on the binade's grid
    if (!(room > 0) || !(inc > 0)) continue;
    // steps i = 1..m start below top - c: m = ceil(room / inc) (rounding only lowers it)
    auto m = static_cast<std::uint64_t>(std::ceil(room / inc));
    m = std::min(m, kmax - k);
    runs_.back().inc = inc;
    s = static_cast<float>(double(s) + double(m) * inc);
    k += m;
    runs_.push_back({k, double(s), 0.0});  // (k reached by a step inside the binade, may continue)
  }
}

float ReplayTable::at(std::uint64_t k) const {
  auto it = std::upper_bound(runs_.begin(), runs_.end(), k, [](std::uint64_t v, const Run& r) { return v < r.k0; });
  --it;
  return static_cast<float>(it->s0 + double(k - it->k0) * it->inc);
}

float replaySum(float c, std::uint64_t k) {
  ReplayTable t;
  t.build(c, k);
  return t.at(k);
}

// ------------------------------------------------------------------ bins

namespace {

constexpr float kDPi = 1.0f / (2.0f * static_cast<float>(M_PI));  // PCL's d_pi_

inline int clampBin(int h, int nr) { return h < 0 ? 0 : (h >= nr ? nr - 1 : h); }
// PCL's binning, literally: f1 (all three), f2/f3 of PFH and FPFH (double
// floor), f2/f3 of PFHRGB (through a float).
inline int binAngle(float f1, int nr) {
  return clampBin(static_cast<int>(std::floor(nr * ((f1 + M_PI) * kDPi))), nr);
}
inline int binUnitD(float f, int nr) { return clampBin(static_cast<int>(std::floor(nr * ((f + 1.0) * 0.5))), nr); }
inline int binUnitF(float f, int nr) {
  const float v = nr * ((f + 1.0) * 0.5);
  return clampBin(static_cast<int>(std::floor(v)), nr);
}

// A polynomial atan on [0, 1] (Abramowitz & Stegun 4.4.49, |error| <= 1e-5);
// with float rounding the angle is within 3e-5 of atan2f's. A pair whose
// approximate angle lies within kAngleMargin (in bins) of an inner bin edge
// takes the exact path.
constexpr float kA1 = 0.9998660f, kA3 = -0.3302995f, kA5 = 0.1801410f, kA7 = -0.0851330f, kA9 = 0.0208351f;
constexpr float kPiF = static_cast<float>(M_PI), kHalfPiF = static_cast<float>(M_PI / 2);
constexpr float kAngleErr = 1e-4f;  // radians, > 3x the bound above
constexpr float kUnitMargin = 2e-5f;  // bins: the float estimate of nr (f + 1) / 2 is within 4e-6
constexpr float kTieMargin = 1e-6f;   // |angle| differences below which acos may round to a tie

struct Neighbourhood {
  std::vector<float> x, y, z, nx, ny, nz;
  std::vector<std::uint8_t> r, g, b;
  std::vector<std::int32_t> id;
  std::size_t n = 0;
  void gather(const PointSoA& s, const std::int32_t* idx, std::size_t m) {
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
};

thread_local std::uint64_t t_exact_pairs = 0;

/// Bins of the pairs (source nb[si], target nb[j]) for j in [begin, end), into
/// out[j - begin]. kSwap: pcl::computePairFeatures (PFH, FPFH: the source is
/// whichever point's normal is more parallel to the offset); otherwise
/// pcl::computeRGBPairFeatures' geometry (always nb[si]). kFloatBins: f2/f3
/// binned through a float (PFHRGB). state: 0 valid, 1 invalid.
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
    const int exact = risky | near1 | near2 | near3 | int(xx == 0.f) | int(yy == 0.f) | int(x1 != x1) |
                      int(x2 != x2) | int(x3 != x3);
    o1[k] = static_cast<std::uint8_t>(i1 < nr ? i1 : nr - 1);
    o2[k] = static_cast<std::uint8_t>(i2 < nr ? i2 : nr - 1);
    o3[k] = static_cast<std::uint8_t>(i3 < nr ? i3 : nr - 1);
    st[k] = static_cast<std::uint8_t>(invalid | ((exact & (invalid ^ 1)) << 1));
  }
}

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

}  // namespace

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

constexpr std::size_t kBlock = 64;  // pair outputs per kernel call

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
