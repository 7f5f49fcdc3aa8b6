// ReplayTable: PCL's float running sums of one increment, replayed for any
// count without adding one by one.
//
// Compiled with -O3 -fno-math-errno -fno-trapping-math -ffp-contract=off
// (see core/CMakeLists.txt), like every file of the pair-feature loops.
#include <algorithm>
#include <cmath>

#include "semloc/pair_features.hpp"

namespace semloc {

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

}  // namespace semloc
