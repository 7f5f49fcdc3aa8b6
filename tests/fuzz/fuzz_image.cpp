// Fuzz target "image": decodeImage over any bytes: binary PGM/PPM (P5/P6,
// 8/16-bit) read by semloc's own decodePnm, everything else by stb_image
// (PNG 8/16-bit, JPEG, BMP, TGA, ...). It may accept or reject (semloc::Error);
// an accepted image must be consistent: 1..2^26 pixels, 1..4 channels,
// width x height x channels samples, 8-bit samples at most 255.
#include <string>

#include "fuzz_common.hpp"
#include "semloc/rgbd.hpp"

extern "C" int SEMLOC_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  semloc::fuzz::rejecting([&] {
    const semloc::Image16 im = semloc::decodeImage(bytes, "fuzz.img");
    if (im.width <= 0 || im.height <= 0 || static_cast<long long>(im.width) * im.height > (1LL << 26))
      __builtin_trap();
    if (im.channels < 1 || im.channels > 4) __builtin_trap();
    if (im.data.size() != static_cast<std::size_t>(im.width) * im.height * im.channels) __builtin_trap();
    if (!im.sixteen_bit)
      for (std::uint16_t v : im.data)
        if (v > 255) __builtin_trap();
  });
  return 0;
}
