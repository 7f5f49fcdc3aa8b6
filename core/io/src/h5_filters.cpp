// The storage of a chunk: its size (chunkRows) and HDF5's filters, as its
// library applies them on write (H5Zshuffle.c, H5Zdeflate.c,
// H5Zfletcher32.c + H5checksum.c), for H5Dwrite_chunk.
#include <zlib.h>

#include <algorithm>
#include <cstring>

#include "h5_internal.hpp"
#include "semloc/h5io.hpp"

namespace semloc {

namespace h5detail {

/// Dataset creation properties: no timestamps, so equal content = equal bytes.
H5::DSetCreatPropList datasetProps() {
  H5::DSetCreatPropList p;
  H5Pset_obj_track_times(p.getId(), false);
  return p;
}

namespace {

void shuffleBytes(const unsigned char* src, std::size_t n, std::size_t elem, unsigned char* dst) {
  const std::size_t count = n / elem;
  if (elem <= 1 || count <= 1) {
    std::memcpy(dst, src, n);
    return;
  }
  for (std::size_t b = 0; b < elem; ++b)
    for (std::size_t i = 0; i < count; ++i) dst[b * count + i] = src[i * elem + b];
  std::memcpy(dst + count * elem, src + count * elem, n - count * elem);  // leftover bytes
}

std::uint32_t fletcher32(const unsigned char* data, std::size_t n) {
  std::size_t len = n / 2;
  std::uint32_t sum1 = 0, sum2 = 0;
  while (len) {
    std::size_t t = len > 360 ? 360 : len;
    len -= t;
    do {
      sum1 += static_cast<std::uint32_t>((std::uint16_t(data[0]) << 8) | std::uint16_t(data[1]));
      data += 2;
      sum2 += sum1;
    } while (--t);
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  if (n % 2) {
    sum1 += static_cast<std::uint32_t>(std::uint16_t(*data) << 8);
    sum2 += sum1;
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  sum1 = (sum1 & 0xffff) + (sum1 >> 16);
  sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  return (sum2 << 16) | sum1;
}

}  // namespace

/// shuffle, deflate, Fletcher32: one chunk's bytes as stored. Empty on failure.
std::vector<unsigned char> filterChunk(const unsigned char* raw, std::size_t n, std::size_t elem) {
  std::vector<unsigned char> shuffled(n);
  shuffleBytes(raw, n, elem, shuffled.data());
  uLongf zn = compressBound(static_cast<uLong>(n));
  std::vector<unsigned char> out(zn + 4);
  if (compress2(out.data(), &zn, shuffled.data(), static_cast<uLong>(n), kDeflateLevel) != Z_OK) return {};
  const std::uint32_t sum = fletcher32(out.data(), zn);
  for (int i = 0; i < 4; ++i) out[zn + static_cast<std::size_t>(i)] = static_cast<unsigned char>(sum >> (8 * i));
  out.resize(zn + 4);
  return out;
}

}  // namespace h5detail

using namespace h5detail;

hsize_t chunkRows(std::size_t row_bytes, hsize_t rows_hint) {
  hsize_t rows = std::max<hsize_t>(1, kChunkBytes / std::max<std::size_t>(1, row_bytes));
  if (rows_hint > 0) rows = std::min(rows, rows_hint);
  return rows;
}

}  // namespace semloc
