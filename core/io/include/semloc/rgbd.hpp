#pragma once
// Frames given as a depth image and a colour image (or read from a MATLAB
// v7.3 file holding them, as NYU Depth v2's labelled set), turned into the
// organized cloud every stage reads, in memory: pixel (u, v) with depth z is
//   x = (u - cx) z / fx,  y = (v - cy) z / fy,  z
// (the camera frame of PCL/OpenNI: x right, y down, z forward), NaN where the
// sensor gave no reading or z is outside the depth range, colour from the same
// pixel of the colour image (depth and colour registered). Images are decoded
// by stb_image (Debian libstb): PNG 8/16-bit; JPEG by libjpeg-turbo (the
// colours of libjpeg-based readers); binary PGM/PPM 8/16-bit by the format's
// definition here (stb 2.27 misreads 16-bit PNM).
//
// In a manifest (docs/manifest.md) an image frame names "depth" and "color"
// files (or "mat" and "index"); the dataset's "depth_encoding" says how a
// depth sample becomes metres. In the artifacts the frame's source is one
// line of JSON (sourceSpec) in /frames/cloud, where a PCD frame has its path.
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "semloc/cloud.hpp"
#include "semloc/params.hpp"

namespace semloc {

/// How a depth sample becomes metres.
struct DepthEncoding {
  /// "scale": z = v / depth_scale (TUM 5000, millimetres 1000);
  /// "sun":   SUN RGB-D's bit rotation, v = (v >> 3) | (v << 13), then v / depth_scale;
  /// "nyu_raw": NYU's raw Kinect disparity, z = 351.3 / (1092.5 - v) (v = 0 or
  ///          v >= 2047 or z <= 0: no reading);
  /// "metres": the samples are metres already (float images, NYU's .mat depths).
  std::string kind = "scale";
  double depth_scale = 1000.0;  // samples per metre ("scale" and "sun")
  /// The 16-bit samples are stored byte-swapped against what the file format
  /// says (NYU's raw PGMs are little-endian despite the P5 header's big-endian).
  bool swap_bytes = false;
  double min_depth = 0.0, max_depth = std::numeric_limits<double>::infinity();  // metres, inclusive

  /// Parse a manifest's "depth_encoding" object; errors name `file` and `where`.
  static DepthEncoding fromJson(const Json& j, const std::string& file, const std::string& where);
  Json toJson() const;
  /// Metres of 16-bit samples (after any byte swap); NaN when no reading or out of range.
  void toMetres(const std::uint16_t* in, std::size_t n, float* out) const;
  float metres(std::uint16_t v) const;  // one sample
  /// Apply the range to a value in metres (NaN outside, and for z <= 0 or non-finite).
  float inRange(double z) const;
};

/// An image frame's source.
struct ImageFrameSource {
  std::string depth, color;  // image files (color "" = no colour)
  std::string mat;           // or: a MATLAB v7.3 (HDF5) file holding the frames
  std::int64_t index = -1;   //     and the frame's index in it (0-based)
  std::string mat_depth = "depths", mat_color = "images";  // its variables (MATLAB: H x W x N, H x W x 3 x N)
  DepthEncoding encoding;
  Camera camera;             // intrinsics at the images' resolution (scaled when they differ)

  /// The file the frame is named by in errors (depth image or .mat).
  const std::string& file() const { return mat.empty() ? depth : mat; }
  /// Every file read for this frame (Make's prerequisites).
  std::vector<std::string> files() const;
};

/// One line of JSON that says all of a frame's source; what /frames/cloud holds.
std::string sourceSpec(const ImageFrameSource& s);
/// True when a /frames/cloud entry is an image frame's spec (not a PCD path).
bool isImageSpec(const std::string& cloud);
/// The inverse of sourceSpec; errors name the spec.
ImageFrameSource parseSourceSpec(const std::string& spec);
/// The files a /frames/cloud entry reads: the PCD, or the images or the .mat.
std::vector<std::string> frameFiles(const std::string& cloud);

/// A decoded image: width x height x channels samples, row-major, interleaved.
struct Image16 {
  int width = 0, height = 0, channels = 0;
  bool sixteen_bit = false;        // the file held 16-bit samples (else 8-bit, kept as 0..255)
  std::vector<std::uint16_t> data;
};
/// Decode an image file's bytes (PNG, JPEG, PGM/PPM, BMP, TGA); `name` names it in errors.
Image16 decodeImage(const std::string& bytes, const std::string& name);
Image16 readImage(const std::string& path);
/// Width and height from an image file's header (nothing decoded).
std::pair<int, int> imageSize(const std::string& path);

/// The organized cloud of a depth map in metres (NaN = none; w*h values,
/// row-major) and an optional colour image (w*h*3 RGB bytes, or empty).
std::shared_ptr<Cloud> backProject(const std::vector<float>& metres, const std::vector<std::uint8_t>& rgb, int width,
                                   int height, const Camera& camera);

/// Read an image frame into a FrameCloud (the camera scaled to the images'
/// size). Throws semloc::Error naming the file and what is wrong.
FrameCloud loadImageFrame(const ImageFrameSource& s);

}  // namespace semloc
