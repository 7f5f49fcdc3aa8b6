// Fuzz target "tum": TUM RGB-D's two list files (rgb.txt, depth.txt) from one
// input, split at its first NUL byte (or in the middle when it has none), each
// read with parseTumList, then paired with associateTum (max_difference
// 0.02 s, importTum's default). Accepted lists must hold plain, finite,
// distinct timestamps; pairs must index both lists, use each image at most
// once, be closer than max_difference and come in colour-time order.
#include <cmath>
#include <set>
#include <string_view>
#include <vector>

#include "fuzz_common.hpp"
#include "semloc/importers.hpp"

namespace semloc::fuzz_tum {
inline void checkList(const std::vector<semloc::TumEntry>& l) {
  if (l.empty()) __builtin_trap();
  std::set<std::string> stamps;
  for (const auto& e : l) {
    if (!std::isfinite(e.time) || e.stamp.empty() || e.file.empty() || e.line < 1) __builtin_trap();
    if (!stamps.insert(e.stamp).second) __builtin_trap();
  }
}
}  // namespace semloc::fuzz_tum

extern "C" int SEMLOC_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  std::size_t cut = all.find('\0');
  const bool nul = cut != std::string_view::npos;
  if (!nul) cut = size / 2;
  const std::string_view a = all.substr(0, cut), b = all.substr(nul ? cut + 1 : cut);
  semloc::fuzz::rejecting([&] {
    const auto rgb = semloc::parseTumList(a, "rgb.txt");
    semloc::fuzz_tum::checkList(rgb);
    const auto depth = semloc::parseTumList(b, "depth.txt");
    semloc::fuzz_tum::checkList(depth);
    const double max_difference = 0.02;
    const auto pairs = semloc::associateTum(rgb, depth, max_difference);
    std::vector<char> ua(rgb.size(), 0), ub(depth.size(), 0);
    double last = -INFINITY;
    for (const auto& [i, j] : pairs) {
      if (i >= rgb.size() || j >= depth.size() || ua[i] || ub[j]) __builtin_trap();
      ua[i] = ub[j] = 1;
      if (!(std::abs(rgb[i].time - depth[j].time) < max_difference)) __builtin_trap();
      if (rgb[i].time < last) __builtin_trap();
      last = rgb[i].time;
    }
  });
  return 0;
}
