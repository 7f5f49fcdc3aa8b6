// Fuzz target "matrix": the readers of import-features over the same bytes:
// parseNpy (.npy), parseFeatureCsv (CSV: frame id, then values) and
// parseIdList (an ids file). An accepted matrix must be consistent: rows x
// cols values, all finite, ids (and their lines) one per row.
#include <cmath>
#include <string_view>

#include "fuzz_common.hpp"
#include "semloc/error.hpp"
#include "semloc/feature_matrix.hpp"

namespace {
void checkMatrixRows(const semloc::FeatureRows& r, bool with_ids) {
  if (r.values.cols == 0 || r.values.rows == 0 || r.values.data.size() != r.values.rows * r.values.cols)
    __builtin_trap();
  for (float v : r.values.data)
    if (!std::isfinite(v)) __builtin_trap();
  if (with_ids && (r.ids.size() != r.values.rows || r.lines.size() != r.values.rows)) __builtin_trap();
  for (const auto& id : r.ids)
    if (id.empty()) __builtin_trap();
}
}  // namespace

extern "C" int SEMLOC_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    checkMatrixRows(semloc::parseNpy(bytes, "x.npy"), false);
  } catch (const semloc::Error&) {
  }
  try {
    checkMatrixRows(semloc::parseFeatureCsv(bytes, "x.csv"), true);
  } catch (const semloc::Error&) {
  }
  try {
    const auto ids = semloc::parseIdList(bytes, "ids.txt");
    if (ids.ids.empty() || ids.ids.size() != ids.lines.size()) __builtin_trap();
    for (const auto& id : ids.ids)
      if (id.empty()) __builtin_trap();
  } catch (const semloc::Error&) {
  }
  return 0;
}
