// Fuzz target "spec": an image frame's source spec (the line of JSON in an
// artifact's /frames/cloud) read with parseSourceSpec, and the input as JSON
// given to DepthEncoding::fromJson (the whole value, and its "depth_encoding"
// when it has one). An accepted spec must name a depth image or a .mat (with
// an index >= 0) and survive sourceSpec -> parseSourceSpec unchanged; an
// accepted encoding must survive toJson -> fromJson, and give NaN or metres
// within its range for every sample tried.
#include <cmath>
#include <cstdio>
#include <string>

#include "fuzz_common.hpp"
#include "semloc/rgbd.hpp"

namespace semloc::fuzz_spec {
inline bool same(const semloc::DepthEncoding& a, const semloc::DepthEncoding& b) {
  return a.kind == b.kind && a.swap_bytes == b.swap_bytes && a.min_depth == b.min_depth &&
         a.max_depth == b.max_depth && ((a.kind != "scale" && a.kind != "sun") || a.depth_scale == b.depth_scale);
}
inline void checkEncoding(const semloc::DepthEncoding& e) {
  if (!same(semloc::DepthEncoding::fromJson(e.toJson(), "again", "depth_encoding"), e)) __builtin_trap();
  for (unsigned v : {0u, 1u, 255u, 256u, 1000u, 2046u, 2047u, 5000u, 32768u, 65535u}) {
    const float m = e.metres(static_cast<std::uint16_t>(v));
    if (!std::isnan(m) && (!(m >= 0) || !std::isfinite(m) || m < e.min_depth || m > e.max_depth)) __builtin_trap();
  }
}
inline void encodingOf(const semloc::Json& j) {
  semloc::fuzz::rejecting([&] { checkEncoding(semloc::DepthEncoding::fromJson(j, "fuzz.json", "depth_encoding")); });
}
}  // namespace semloc::fuzz_spec

extern "C" int SEMLOC_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  semloc::fuzz::rejecting([&] {
    const semloc::ImageFrameSource s = semloc::parseSourceSpec(text);
    if (s.mat.empty() == s.depth.empty() || (!s.mat.empty() && s.index < 0)) __builtin_trap();
    if (!semloc::isImageSpec(semloc::sourceSpec(s))) __builtin_trap();
    semloc::ImageFrameSource t;
    try {
      t = semloc::parseSourceSpec(semloc::sourceSpec(s));
    } catch (const semloc::Error& e) {
      std::fprintf(stderr, "semloc-fuzz: sourceSpec of an accepted spec is refused: %s\n", e.what());
      __builtin_trap();
    }
    if (t.depth != s.depth || t.color != s.color || t.mat != s.mat || t.index != s.index ||
        (!s.mat.empty() && (t.mat_depth != s.mat_depth || t.mat_color != s.mat_color)) ||
        !semloc::fuzz_spec::same(t.encoding, s.encoding) || t.camera.fx != s.camera.fx ||
        t.camera.fy != s.camera.fy || t.camera.cx != s.camera.cx || t.camera.cy != s.camera.cy ||
        t.camera.width != s.camera.width || t.camera.height != s.camera.height)
      __builtin_trap();
    semloc::fuzz_spec::checkEncoding(s.encoding);
  });
  const semloc::Json j = semloc::Json::parse(text, nullptr, false);  // no exceptions: discarded on bad JSON
  if (j.is_discarded()) return 0;
  semloc::fuzz_spec::encodingOf(j);
  if (j.is_object() && j.contains("depth_encoding")) semloc::fuzz_spec::encodingOf(j["depth_encoding"]);
  return 0;
}
