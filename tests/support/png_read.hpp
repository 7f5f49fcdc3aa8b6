#pragma once
// Decoding the PNGs show writes, with Cairo (the library that wrote them),
// for pixel checks: RGB per pixel.
#include <cairo.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace semloc::test {

struct Png {
  int width = 0, height = 0;
  std::vector<std::uint32_t> px;  // 0xRRGGBB per pixel, row-major
  std::array<std::uint8_t, 3> at(int x, int y) const {
    const std::uint32_t v = px.at(std::size_t(y) * width + x);
    return {std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v)};
  }
};

inline Png readPng(const std::string& path) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    throw std::runtime_error("cannot decode " + path);
  }
  Png p;
  p.width = cairo_image_surface_get_width(s);
  p.height = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* d = cairo_image_surface_get_data(s);
  p.px.resize(std::size_t(p.width) * p.height);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x)
      p.px[std::size_t(y) * p.width + x] = reinterpret_cast<const std::uint32_t*>(d + std::size_t(y) * stride)[x] & 0xffffffu;
  cairo_surface_destroy(s);
  return p;
}

}  // namespace semloc::test
