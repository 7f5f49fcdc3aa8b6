// Fuzz target "manifest": parseManifest (the reader behind loadManifest) over
// any text; it may only accept or throw semloc::Error.
#include <string_view>

#include "fuzz_common.hpp"
#include "semloc/error.hpp"
#include "semloc/manifest.hpp"

extern "C" int SEMLOC_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    semloc::Manifest m = semloc::parseManifest(text, "/fuzz/data/m.json");
    for (const auto& [name, frames] : m.sequences) (void)m.frameTable(name);
  } catch (const semloc::Error&) {
  }
  return 0;
}
