#pragma once
// The real Kinect frames at half resolution (320x240: every second pixel of
// every second row), for the tests that sweep every plug-in over all seven
// frames: still organized real sensor frames (their NaN holes, noise, scenes
// and colours), a quarter of the points, and the camera that projects them
// exactly. The checks on the full 640x480 frame stay with the tests that
// compare against PCL on office1.
#include <memory>
#include <string>

#include "semloc/cloud.hpp"

namespace semloc::test {

inline FrameCloud halfResolution(const FrameCloud& f) {
  const Cloud& c = *f.cloud;
  auto half = std::make_shared<Cloud>();
  half->width = c.width / 2;
  half->height = c.height / 2;
  half->is_dense = false;
  half->points.reserve(std::size_t(half->width) * half->height);
  for (std::uint32_t v = 0; v < half->height; ++v)
    for (std::uint32_t u = 0; u < half->width; ++u) half->points.push_back(c(2 * u, 2 * v));
  FrameCloud out;
  out.path = f.path + " (half resolution)";
  out.cloud = half;
  out.has_color = f.has_color;
  // pixel (u, v) is the full frame's (2u, 2v): x = (2u - cx) z / fx = (u - cx/2) z / (fx/2)
  out.camera = f.camera;
  out.camera.fx /= 2;
  out.camera.fy /= 2;
  out.camera.cx /= 2;
  out.camera.cy /= 2;
  out.camera.width = static_cast<int>(half->width);
  out.camera.height = static_cast<int>(half->height);
  return out;
}

}  // namespace semloc::test
