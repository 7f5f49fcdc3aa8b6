// Fuzz target "sun": parseSunIntrinsics (SUN RGB-D's intrinsics.txt, a 3 x 3
// K) over any text. An accepted K must give a camera with positive, finite fx
// and fy and finite cx, cy.
#include <cmath>
#include <string_view>

#include "fuzz_common.hpp"
#include "semloc/importers.hpp"

extern "C" int SEMLOC_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  semloc::fuzz::rejecting([&] {
    const semloc::Camera c = semloc::parseSunIntrinsics(text, "intrinsics.txt");
    if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.fx) || !std::isfinite(c.fy) || !std::isfinite(c.cx) ||
        !std::isfinite(c.cy))
      __builtin_trap();
  });
  return 0;
}
