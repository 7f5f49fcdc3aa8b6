#include "semloc/rgbd.hpp"

#include <hdf5.h>
#include <stb_image.h>
#include <turbojpeg.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "semloc/error.hpp"

namespace semloc {

namespace {

double number(const Json& j, const char* key, double def, const std::string& file, const std::string& where) {
  if (!j.contains(key)) return def;
  if (!j.at(key).is_number()) fail(file, where + ": \"" + key + "\" must be a number");
  return j.at(key).get<double>();
}

const char* kEncodingKeys[] = {"kind", "depth_scale", "swap_bytes", "min_depth", "max_depth"};

}  // namespace

DepthEncoding DepthEncoding::fromJson(const Json& j, const std::string& file, const std::string& where) {
  if (!j.is_object()) fail(file, where + " must be an object");
  for (const auto& [k, _] : j.items()) {
    bool known = false;
    for (const char* key : kEncodingKeys) known |= k == key;
    if (!known)
      fail(file, where + ": unknown key \"" + k + "\" (known keys: kind, depth_scale, swap_bytes, min_depth, max_depth)");
  }
  DepthEncoding e;
  if (j.contains("kind")) {
    if (!j["kind"].is_string()) fail(file, where + ": \"kind\" must be a string");
    e.kind = j["kind"].get<std::string>();
  }
  if (e.kind != "scale" && e.kind != "sun" && e.kind != "nyu_raw" && e.kind != "metres")
    fail(file, where + ": \"kind\" '" + e.kind + "' is not one of scale, sun, nyu_raw, metres");
  e.depth_scale = number(j, "depth_scale", e.depth_scale, file, where);
  if (!(e.depth_scale > 0) || !std::isfinite(e.depth_scale))
    fail(file, where + ": \"depth_scale\" must be a positive number (samples per metre)");
  if (j.contains("swap_bytes")) {
    if (!j["swap_bytes"].is_boolean()) fail(file, where + ": \"swap_bytes\" must be true or false");
    e.swap_bytes = j["swap_bytes"].get<bool>();
  }
  e.min_depth = number(j, "min_depth", e.min_depth, file, where);
  e.max_depth = number(j, "max_depth", e.max_depth, file, where);
  if (!(e.min_depth >= 0) || !(e.max_depth > e.min_depth))
    fail(file, where + ": the depth range needs 0 <= min_depth < max_depth (metres)");
  return e;
}

Json DepthEncoding::toJson() const {
  Json j = {{"kind", kind}};
  if (kind == "scale" || kind == "sun") j["depth_scale"] = depth_scale;
  if (swap_bytes) j["swap_bytes"] = true;
  if (min_depth > 0) j["min_depth"] = min_depth;
  if (std::isfinite(max_depth)) j["max_depth"] = max_depth;
  return j;
}

float DepthEncoding::inRange(double z) const {
  if (!(z > 0) || !std::isfinite(z)) return std::numeric_limits<float>::quiet_NaN();
  const float f = static_cast<float>(z);
  if (f < min_depth || f > max_depth) return std::numeric_limits<float>::quiet_NaN();
  return f;
}

void DepthEncoding::toMetres(const std::uint16_t* in, std::size_t n, float* out) const {
  const bool sun = kind == "sun", nyu = kind == "nyu_raw";  // decided once, not per pixel
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    std::uint16_t v = in[i];
    if (swap_bytes) v = static_cast<std::uint16_t>((v >> 8) | (v << 8));
    if (sun) v = static_cast<std::uint16_t>((v >> 3) | (v << 13));
    if (v == 0 || (nyu && v >= 2047))
      out[i] = nan;
    else
      out[i] = inRange(nyu ? 351.3 / (1092.5 - v) : v / depth_scale);
  }
}

float DepthEncoding::metres(std::uint16_t v) const {
  float z;
  toMetres(&v, 1, &z);
  return z;
}

std::vector<std::string> ImageFrameSource::files() const {
  if (!mat.empty()) return {mat};
  std::vector<std::string> f{depth};
  if (!color.empty()) f.push_back(color);
  return f;
}

std::string sourceSpec(const ImageFrameSource& s) {
  Json j = Json::object();
  if (s.mat.empty()) {
    j["depth"] = s.depth;
    if (!s.color.empty()) j["color"] = s.color;
  } else {
    j["mat"] = s.mat;
    j["index"] = s.index;
    j["mat_depth"] = s.mat_depth;
    j["mat_color"] = s.mat_color;
  }
  j["depth_encoding"] = s.encoding.toJson();
  j["camera"] = cameraJson(s.camera);
  return j.dump();
}

bool isImageSpec(const std::string& cloud) { return !cloud.empty() && cloud.front() == '{'; }

ImageFrameSource parseSourceSpec(const std::string& spec) {
  const std::string name = "frame source " + spec;
  Json j;
  try {
    j = Json::parse(spec);
  } catch (const Json::exception& e) {
    fail(name, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) fail(name, "not a JSON object");
  ImageFrameSource s;
  auto str = [&](const char* key, std::string& out) {
    if (!j.contains(key)) return;
    if (!j[key].is_string() || j[key].get<std::string>().empty()) fail(name, std::string("\"") + key + "\" must be a non-empty string");
    out = j[key].get<std::string>();
  };
  str("depth", s.depth);
  str("color", s.color);
  str("mat", s.mat);
  str("mat_depth", s.mat_depth);
  str("mat_color", s.mat_color);
  if (s.mat.empty() == s.depth.empty()) fail(name, "needs \"depth\" (an image) or \"mat\" (a .mat file), not both");
  if (!s.mat.empty()) {
    if (!j.contains("index") || !j["index"].is_number_integer() || j["index"].get<std::int64_t>() < 0)
      fail(name, "\"index\" must be a whole number >= 0");
    s.index = j["index"].get<std::int64_t>();
  }
  if (j.contains("depth_encoding")) s.encoding = DepthEncoding::fromJson(j["depth_encoding"], name, "depth_encoding");
  if (j.contains("camera")) s.camera = cameraFromJson(j["camera"], s.camera, name, "camera");
  return s;
}

std::vector<std::string> frameFiles(const std::string& cloud) {
  return isImageSpec(cloud) ? parseSourceSpec(cloud).files() : std::vector<std::string>{cloud};
}

// ---------------------------------------------------------------- images
namespace {

/// Binary PGM/PPM (P5/P6), 8- or 16-bit. stb_image 2.27 (Debian 12) returns
/// 16-bit PNM samples in host byte order where the format says big-endian (a
/// bug later stb releases fix), so these two formats are read here, by the
/// format's definition (netpbm's pgm(5)/ppm(5)): whitespace-separated width,
/// height and maxval with # comments, one whitespace byte, then the samples,
/// big-endian when maxval > 255.
Image16 decodePnm(const std::string& bytes, const std::string& name) {
  const bool colour = bytes[1] == '6';
  std::size_t pos = 2;
  auto field = [&](const char* what) -> long {
    for (;;) {
      while (pos < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[pos]))) ++pos;
      if (pos < bytes.size() && bytes[pos] == '#') {
        while (pos < bytes.size() && bytes[pos] != '\n' && bytes[pos] != '\r') ++pos;
        continue;
      }
      break;
    }
    long v = 0;
    const std::size_t start = pos;
    while (pos < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[pos])) && pos - start < 9)
      v = v * 10 + (bytes[pos++] - '0');
    if (pos == start || (pos < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[pos]))))
      fail(name, std::string("PNM header: bad ") + what);
    return v;
  };
  const long w = field("width"), h = field("height"), maxval = field("maxval");
  if (pos >= bytes.size() || !std::isspace(static_cast<unsigned char>(bytes[pos])))
    fail(name, "PNM header: no whitespace after maxval");
  ++pos;
  if (w <= 0 || h <= 0 || w * h > (1L << 26)) fail(name, "PNM of " + std::to_string(w) + " x " + std::to_string(h) + " pixels: semloc reads 1 to 2^26");
  if (maxval <= 0 || maxval > 65535) fail(name, "PNM maxval " + std::to_string(maxval) + " is not 1..65535");
  Image16 im;
  im.width = static_cast<int>(w);
  im.height = static_cast<int>(h);
  im.channels = colour ? 3 : 1;
  im.sixteen_bit = maxval > 255;
  const std::size_t n = static_cast<std::size_t>(w) * h * im.channels, bps = im.sixteen_bit ? 2 : 1;
  if (bytes.size() - pos < n * bps)
    fail(name, "PNM data truncated: " + std::to_string(bytes.size() - pos) + " bytes for " + std::to_string(n * bps));
  im.data.resize(n);
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + pos);
  for (std::size_t i = 0; i < n; ++i) im.data[i] = bps == 2 ? static_cast<std::uint16_t>((p[2 * i] << 8) | p[2 * i + 1]) : p[i];
  return im;
}

/// JPEG through libjpeg-turbo (Debian libturbojpeg0-dev) with libjpeg's
/// default decoding (accurate integer IDCT, smooth chroma upsampling): the
/// colours libjpeg-based readers (Open3D, PIL, OpenCV) give, to the level;
/// stb's own decoder differs from them by a few levels.
Image16 decodeJpeg(const std::string& bytes, const std::string& name) {
  struct Handle {
    tjhandle h = tjInitDecompress();
    ~Handle() {
      if (h) tjDestroy(h);
    }
  } t;
  if (!t.h) fail(name, "cannot start the JPEG decoder");
  auto* buf = reinterpret_cast<unsigned char*>(const_cast<char*>(bytes.data()));
  const auto len = static_cast<unsigned long>(bytes.size());
  int w = 0, h = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(t.h, buf, len, &w, &h, &subsamp, &colorspace) != 0)
    fail(name, std::string("cannot decode as a JPEG: ") + tjGetErrorStr2(t.h));
  if (w <= 0 || h <= 0 || static_cast<long long>(w) * h > (1LL << 26))
    fail(name, "image of " + std::to_string(w) + " x " + std::to_string(h) + " pixels: semloc reads at most 2^26 pixels");
  std::vector<unsigned char> rgb(static_cast<std::size_t>(w) * h * 3);
  if (tjDecompress2(t.h, buf, len, rgb.data(), w, 0, h, TJPF_RGB, TJFLAG_ACCURATEDCT) != 0 &&
      tjGetErrorCode(t.h) == TJERR_FATAL)
    fail(name, std::string("cannot decode JPEG: ") + tjGetErrorStr2(t.h));
  Image16 im;
  im.width = w;
  im.height = h;
  im.channels = 3;
  im.data.assign(rgb.begin(), rgb.end());
  return im;
}

/// A PNG's chunks must lie within the file before stb reads it: stb 2.27
/// grows its IDAT buffer to a chunk's claimed length before it checks that
/// the bytes are there (a 110-byte file asked for 2 GiB; fuzz finding image-1).
void checkPngChunks(const std::string& bytes, const std::string& name) {
  std::size_t pos = 8;  // after the signature
  while (pos < bytes.size()) {
    if (bytes.size() - pos < 12) fail(name, "PNG truncated inside a chunk header at byte " + std::to_string(pos));
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + pos);
    const std::size_t len = (std::size_t(p[0]) << 24) | (std::size_t(p[1]) << 16) | (std::size_t(p[2]) << 8) | p[3];
    if (len > bytes.size() - pos - 12)
      fail(name, "PNG chunk at byte " + std::to_string(pos) + " claims " + std::to_string(len) + " bytes, the file has " +
                     std::to_string(bytes.size() - pos - 12) + " left");
    if (std::memcmp(p + 4, "IEND", 4) == 0) return;
    pos += 12 + len;
  }
  fail(name, "PNG without an IEND chunk (truncated)");
}

}  // namespace

Image16 decodeImage(const std::string& bytes, const std::string& name) {
  if (bytes.size() >= 3 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '6') &&
      std::isspace(static_cast<unsigned char>(bytes[2])))
    return decodePnm(bytes, name);
  if (bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xFF && static_cast<unsigned char>(bytes[1]) == 0xD8 &&
      static_cast<unsigned char>(bytes[2]) == 0xFF)
    return decodeJpeg(bytes, name);
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0) checkPngChunks(bytes, name);
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) fail(name, "image file too large");
  const auto* buf = reinterpret_cast<const stbi_uc*>(bytes.data());
  const int len = static_cast<int>(bytes.size());
  int w = 0, h = 0, n = 0;
  if (!stbi_info_from_memory(buf, len, &w, &h, &n))
    fail(name, std::string("cannot decode as an image (PNG, JPEG, PGM/PPM): ") + stbi_failure_reason());
  // a bound on what a depth camera makes; stb would allocate whatever a header says
  if (w <= 0 || h <= 0 || static_cast<long long>(w) * h > (1LL << 26))
    fail(name, "image of " + std::to_string(w) + " x " + std::to_string(h) + " pixels: semloc reads at most 2^26 pixels");
  Image16 im;
  im.sixteen_bit = stbi_is_16_bit_from_memory(buf, len) != 0;
  if (im.sixteen_bit) {
    stbi_us* p = stbi_load_16_from_memory(buf, len, &w, &h, &n, 0);
    if (!p) fail(name, std::string("cannot decode image: ") + stbi_failure_reason());
    im.data.assign(p, p + static_cast<std::size_t>(w) * h * n);
    stbi_image_free(p);
  } else {
    stbi_uc* p = stbi_load_from_memory(buf, len, &w, &h, &n, 0);
    if (!p) fail(name, std::string("cannot decode image: ") + stbi_failure_reason());
    im.data.assign(p, p + static_cast<std::size_t>(w) * h * n);
    stbi_image_free(p);
  }
  im.width = w;
  im.height = h;
  im.channels = n;
  return im;
}

Image16 readImage(const std::string& path) {
  if (!std::filesystem::exists(path)) fail(path, "no such image file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open image");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, "cannot read image");
  return decodeImage(text.str(), path);
}

std::pair<int, int> imageSize(const std::string& path) {
  if (!std::filesystem::exists(path)) fail(path, "no such image file");
  int w = 0, h = 0, n = 0;
  if (!stbi_info(path.c_str(), &w, &h, &n))
    fail(path, std::string("cannot read as an image (PNG, JPEG, PGM/PPM): ") + stbi_failure_reason());
  return {w, h};
}

std::shared_ptr<Cloud> backProject(const std::vector<float>& metres, const std::vector<std::uint8_t>& rgb, int width,
                                   int height, const Camera& camera) {
  auto cloud = std::make_shared<Cloud>();
  cloud->width = static_cast<std::uint32_t>(width);
  cloud->height = static_cast<std::uint32_t>(height);
  cloud->is_dense = false;
  cloud->points.resize(static_cast<std::size_t>(width) * height);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * width + u;
      PointT& p = cloud->points[i];
      const float z = metres[i];
      if (std::isfinite(z)) {
        p.x = static_cast<float>((u - camera.cx) * static_cast<double>(z) / camera.fx);
        p.y = static_cast<float>((v - camera.cy) * static_cast<double>(z) / camera.fy);
        p.z = z;
      } else {
        p.x = p.y = p.z = nan;
      }
      if (!rgb.empty()) {
        p.r = rgb[3 * i];
        p.g = rgb[3 * i + 1];
        p.b = rgb[3 * i + 2];
      } else {
        p.r = p.g = p.b = 0;
      }
      p.a = 255;
    }
  return cloud;
}

namespace {

/// RGB bytes of a colour image (grey replicated, alpha dropped, 16-bit scaled to 8).
std::vector<std::uint8_t> rgbOf(const Image16& im, const std::string& name) {
  if (im.channels < 1 || im.channels > 4) fail(name, "colour image with " + std::to_string(im.channels) + " channels");
  std::vector<std::uint8_t> out(static_cast<std::size_t>(im.width) * im.height * 3);
  const int n = im.channels;
  for (std::size_t i = 0; i < static_cast<std::size_t>(im.width) * im.height; ++i)
    for (int c = 0; c < 3; ++c) {
      std::uint16_t v = im.data[i * n + (n >= 3 ? c : 0)];
      out[3 * i + c] = static_cast<std::uint8_t>(im.sixteen_bit ? (v + 128) / 257 : v);
    }
  return out;
}

/// A MATLAB v7.3 file's frame: depth H x W (metres or samples) and colour
/// H x W x 3, as MATLAB writes them column-major (HDF5 sees N x W x H and
/// N x 3 x W x H). Read as hyperslabs: one frame, not the whole variable.
struct MatFrame {
  int width = 0, height = 0;
  std::vector<float> depth;           // row-major H x W, as stored (before the encoding)
  std::vector<std::uint8_t> rgb;      // row-major H x W x 3
};

MatFrame readMatFrame(const ImageFrameSource& s) {
  const std::string& file = s.mat;
  if (!std::filesystem::exists(file)) fail(file, "no such .mat file");
  H5E_auto2_t old_func;
  void* old_data;
  H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  struct Restore {
    H5E_auto2_t f;
    void* d;
    ~Restore() { H5Eset_auto2(H5E_DEFAULT, f, d); }
  } restore{old_func, old_data};
  struct Id {
    hid_t id;
    herr_t (*close)(hid_t);
    ~Id() {
      if (id >= 0) close(id);
    }
  };
  Id f{H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (f.id < 0) fail(file, "cannot open as a MATLAB v7.3 (HDF5) file");
  // frame s.index of variable `var` (rank dims, frames first as HDF5 sees MATLAB's last) into `out`
  auto slab = [&](const std::string& var, int rank, hid_t mem_type, auto& out, std::vector<hsize_t>& dims) {
    Id d{H5Dopen2(f.id, var.c_str(), H5P_DEFAULT), H5Dclose};
    if (d.id < 0) fail(file, "has no variable '" + var + "'");
    Id sp{H5Dget_space(d.id), H5Sclose};
    if (H5Sget_simple_extent_ndims(sp.id) != rank)
      fail(file, "variable '" + var + "' has " + std::to_string(H5Sget_simple_extent_ndims(sp.id)) +
                     " dimensions, expected " + std::to_string(rank));
    dims.assign(static_cast<std::size_t>(rank), 0);
    H5Sget_simple_extent_dims(sp.id, dims.data(), nullptr);
    if (static_cast<hsize_t>(s.index) >= dims[0])
      fail(file, "variable '" + var + "' has " + std::to_string(dims[0]) + " frames, no frame " + std::to_string(s.index));
    std::vector<hsize_t> start(static_cast<std::size_t>(rank), 0), count = dims;
    start[0] = static_cast<hsize_t>(s.index);
    count[0] = 1;
    hsize_t total = 1;
    for (int k = 1; k < rank; ++k) total *= dims[static_cast<std::size_t>(k)];
    if (total == 0 || total > (hsize_t(1) << 28)) fail(file, "variable '" + var + "': frame size out of bounds");
    out.resize(static_cast<std::size_t>(total));
    H5Sselect_hyperslab(sp.id, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    Id mem{H5Screate_simple(1, &total, nullptr), H5Sclose};
    if (H5Dread(d.id, mem_type, mem.id, sp.id, H5P_DEFAULT, out.data()) < 0)
      fail(file, "cannot read frame " + std::to_string(s.index) + " of variable '" + var + "'");
  };
  MatFrame m;
  std::vector<hsize_t> dd, cd;
  std::vector<float> depth;
  slab(s.mat_depth, 3, H5T_NATIVE_FLOAT, depth, dd);
  const std::size_t W = dd[1], H = dd[2];
  if (W > 65535 || H > 65535) fail(file, "variable '" + s.mat_depth + "': frame size out of bounds");
  m.width = static_cast<int>(W);
  m.height = static_cast<int>(H);
  m.depth.resize(W * H);
  for (std::size_t u = 0; u < W; ++u)
    for (std::size_t v = 0; v < H; ++v) m.depth[v * W + u] = depth[u * H + v];
  if (!s.mat_color.empty()) {
    std::vector<std::uint8_t> col;
    slab(s.mat_color, 4, H5T_NATIVE_UINT8, col, cd);
    if (cd[1] != 3 || cd[2] != W || cd[3] != H)
      fail(file, "variable '" + s.mat_color + "' is not H x W x 3 x N with the depths' H x W");
    m.rgb.resize(W * H * 3);
    for (std::size_t c = 0; c < 3; ++c)
      for (std::size_t u = 0; u < W; ++u)
        for (std::size_t v = 0; v < H; ++v) m.rgb[(v * W + u) * 3 + c] = col[(c * W + u) * H + v];
  }
  return m;
}

}  // namespace

FrameCloud loadImageFrame(const ImageFrameSource& s) {
  int w = 0, h = 0;
  std::vector<float> metres;
  std::vector<std::uint8_t> rgb;
  if (!s.mat.empty()) {
    MatFrame m = readMatFrame(s);
    w = m.width;
    h = m.height;
    metres.resize(m.depth.size());
    for (std::size_t i = 0; i < m.depth.size(); ++i)
      metres[i] = s.encoding.kind == "metres"
                      ? s.encoding.inRange(m.depth[i])
                      : (m.depth[i] >= 0 && m.depth[i] <= 65535 && m.depth[i] == std::floor(m.depth[i])
                             ? s.encoding.metres(static_cast<std::uint16_t>(m.depth[i]))
                             : std::numeric_limits<float>::quiet_NaN());
    rgb = std::move(m.rgb);
  } else {
    const Image16 d = readImage(s.depth);
    if (d.channels != 1)
      fail(s.depth, "depth image has " + std::to_string(d.channels) + " channels, expected 1 (a 16-bit grey image)");
    if (s.encoding.kind == "metres")
      fail(s.depth, "depth_encoding \"metres\" is for .mat frames; an image's depth needs scale, sun or nyu_raw");
    if (!d.sixteen_bit) fail(s.depth, "depth image has 8-bit samples, expected 16-bit");
    w = d.width;
    h = d.height;
    metres.resize(d.data.size());
    s.encoding.toMetres(d.data.data(), d.data.size(), metres.data());
    if (!s.color.empty()) {
      const Image16 c = readImage(s.color);
      if (c.width != w || c.height != h)
        fail(s.color, "colour image is " + std::to_string(c.width) + " x " + std::to_string(c.height) +
                          ", its depth image " + s.depth + " is " + std::to_string(w) + " x " + std::to_string(h) +
                          " (semloc needs registered depth and colour of one size)");
      rgb = rgbOf(c, s.color);
    }
  }
  FrameCloud f;
  f.path = s.file();
  f.camera = s.camera.scaledTo(w, h);
  f.has_color = !rgb.empty();
  f.cloud = backProject(metres, rgb, w, h, f.camera);
  return f;
}

}  // namespace semloc
