// Fuzz target "csv": the labels CSV ("frame,label") and classes CSV
// ("code,name") readers of semloc-manifest over the same text.
#include <string_view>

#include "fuzz_common.hpp"
#include "semloc/error.hpp"
#include "semloc/manifest.hpp"

extern "C" int SEMLOC_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    for (const auto& r : semloc::parseLabelsCsv(text, "labels.csv"))
      if (r.frame.empty() || r.label.empty() || r.line < 1) __builtin_trap();
  } catch (const semloc::Error&) {
  }
  try {
    for (const auto& [code, name] : semloc::parseClassesCsv(text, "classes.csv"))
      if (code.empty() || name.empty()) __builtin_trap();
  } catch (const semloc::Error&) {
  }
  return 0;
}
