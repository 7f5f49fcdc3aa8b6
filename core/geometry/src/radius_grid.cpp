// RadiusGrid: FLANN's radius search (the same neighbours, distances and
// order) over columns of the surface points sorted by z.
//
// Compiled with -O3 -fno-math-errno -fno-trapping-math -ffp-contract=off
// (see core/CMakeLists.txt), like every file of the pair-feature loops: the
// distance loop vectorizes, and no multiply-add is fused, so the distances
// are the float operations FLANN performs.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "semloc/pair_features.hpp"
#include "semloc/parallel.hpp"

namespace semloc {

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

}  // namespace semloc
