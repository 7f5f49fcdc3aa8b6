#include "semloc/cloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "semloc/error.hpp"
#include "semloc/parallel.hpp"
#include "semloc/pcd_check.hpp"
#include "semloc/rgbd.hpp"
#include "semloc/spare.hpp"

namespace semloc {

Camera Camera::scaledTo(int w, int h) const {
  Camera c = *this;
  if (width > 0 && height > 0 && (w != width || h != height)) {
    double sx = double(w) / width, sy = double(h) / height;
    c.fx = fx * sx;
    c.fy = fy * sy;
    c.cx = (cx + 0.5) * sx - 0.5;
    c.cy = (cy + 0.5) * sy - 0.5;
  }
  c.width = w;
  c.height = h;
  return c;
}

namespace {

double cameraNumber(const Json& c, const char* key, double def, const std::string& path, const std::string& where) {
  if (!c.contains(key)) return def;
  const Json& v = c.at(key);
  if (!v.is_number()) fail(path, where + ": \"" + key + "\" must be a number");
  return v.get<double>();
}

int cameraInt(const Json& c, const char* key, int def, const std::string& path, const std::string& where) {
  if (!c.contains(key)) return def;
  const Json& v = c.at(key);
  if (!v.is_number()) fail(path, where + ": \"" + key + "\" must be a number");
  const double d = v.get<double>();
  if (d <= 0) fail(path, where + ": fx, fy, width and height must be positive");
  if (d != std::floor(d) || d > 1e6)
    fail(path, where + ": \"" + key + "\" must be a whole number of pixels (at most 1000000)");
  return static_cast<int>(d);
}

std::uint8_t pclDatatype(const PcdField& f) {
  switch (f.type) {
    case 'F': return f.size == 8 ? pcl::PCLPointField::FLOAT64 : pcl::PCLPointField::FLOAT32;
    case 'U':
      return f.size == 1   ? pcl::PCLPointField::UINT8
             : f.size == 2 ? pcl::PCLPointField::UINT16
             : f.size == 4 ? pcl::PCLPointField::UINT32
                           : pcl::PCLPointField::UINT64;
    default:
      return f.size == 1   ? pcl::PCLPointField::INT8
             : f.size == 2 ? pcl::PCLPointField::INT16
             : f.size == 4 ? pcl::PCLPointField::INT32
                           : pcl::PCLPointField::INT64;
  }
}

/// What PCL's PCDReader::read + fromPCLPointCloud2 make of a checked binary
/// or binary_compressed body, point blocks unpacked in parallel: the fields
/// PCL would map (createMapping, the same matches: rgb or rgba into rgba),
/// default-constructed points elsewhere, and is_dense false when any
/// floating-point value of any field is not finite (readBodyBinary's check).
/// `body` is the file's data (binary: point after point) or the decompressed
/// data (binary_compressed: field after field).
void unpackPcd(const PcdInfo& info, const char* body, bool by_field, Cloud& cloud) {
  std::vector<pcl::PCLPointField> fields;
  std::vector<std::size_t> field_base;  // by_field: where a field's values start in body
  std::size_t offset = 0, base = 0;
  for (const auto& f : info.fields) {
    pcl::PCLPointField pf;
    pf.name = f.name;
    pf.offset = static_cast<pcl::uindex_t>(offset);
    pf.datatype = pclDatatype(f);
    pf.count = f.count;
    fields.push_back(pf);
    field_base.push_back(base);
    offset += std::size_t(f.size) * f.count;
    base += std::size_t(f.size) * f.count * info.points;
  }
  pcl::MsgFieldMap map;
  pcl::createMapping<PointT>(fields, map);
  // each mapped run of bytes cut into the pieces that lie in one file field
  struct Piece {
    std::size_t field, within, struct_offset, size;
  };
  std::vector<Piece> pieces;
  for (const auto& m : map)
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const std::size_t fb = fields[k].offset, fe = fb + std::size_t(info.fields[k].size) * info.fields[k].count;
      const std::size_t a = std::max<std::size_t>(fb, m.serialized_offset),
                        b = std::min<std::size_t>(fe, m.serialized_offset + m.size);
      if (a < b) pieces.push_back({k, a - fb, m.struct_offset + (a - m.serialized_offset), b - a});
    }
  const std::size_t n = info.points, ps = info.point_size;
  cloud.header = {};
  cloud.width = info.width;
  cloud.height = info.height;
  cloud.is_dense = true;
  cloud.sensor_origin_ = Eigen::Vector4f::Zero();
  cloud.sensor_orientation_ = Eigen::Quaternionf::Identity();
  cloud.points.resize(n);  // a reused cloud keeps its pages; every point is reset below
  constexpr std::size_t kBlock = 16384;
  const std::size_t nblocks = (n + kBlock - 1) / kBlock;
  std::vector<char> finite(nblocks, 1);
  auto* out = reinterpret_cast<std::uint8_t*>(cloud.points.data());
  parallelBlocks(n, kBlock, [&](std::size_t a, std::size_t b) {
    for (std::size_t i = a; i < b; ++i) {
      cloud.points[i] = PointT();  // what fromPCLPointCloud2's resize leaves in the fields not mapped
      for (const Piece& p : pieces) {
        const PcdField& f = info.fields[p.field];
        const std::size_t fs = std::size_t(f.size) * f.count;
        const char* src = by_field ? body + field_base[p.field] + i * fs + p.within
                                   : body + i * ps + fields[p.field].offset + p.within;
        std::memcpy(out + i * sizeof(PointT) + p.struct_offset, src, p.size);
      }
    }
    bool ok = true;
    for (std::size_t k = 0; k < fields.size() && ok; ++k) {
      const PcdField& f = info.fields[k];
      if (f.type != 'F') continue;
      const std::size_t fs = std::size_t(f.size) * f.count;
      for (std::size_t i = a; i < b && ok; ++i)
        for (std::uint32_t c = 0; c < f.count && ok; ++c) {
          const char* src = by_field ? body + field_base[k] + i * fs + c * f.size
                                     : body + i * ps + fields[k].offset + c * f.size;
          if (f.size == 8) {
            double v;
            std::memcpy(&v, src, 8);
            ok = std::isfinite(v);
          } else {
            float v;
            std::memcpy(&v, src, 4);
            ok = std::isfinite(v);
          }
        }
    }
    finite[a / kBlock] = ok;
  });
  cloud.is_dense = std::all_of(finite.begin(), finite.end(), [](char c) { return c != 0; });
}

}  // namespace

Camera cameraFromJson(const Json& j, Camera c, const std::string& path, const std::string& where) {
  if (!j.is_object()) fail(path, "\"" + where + "\" must be an object");
  for (const auto& [k, _] : j.items())
    if (k != "fx" && k != "fy" && k != "cx" && k != "cy" && k != "width" && k != "height")
      fail(path, where + ": unknown key \"" + k + "\" (known keys: fx, fy, cx, cy, width, height)");
  c.fx = cameraNumber(j, "fx", c.fx, path, where);
  c.fy = cameraNumber(j, "fy", c.fy, path, where);
  c.cx = cameraNumber(j, "cx", c.cx, path, where);
  c.cy = cameraNumber(j, "cy", c.cy, path, where);
  c.width = cameraInt(j, "width", c.width, path, where);
  c.height = cameraInt(j, "height", c.height, path, where);
  if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.fx) || !std::isfinite(c.fy) || !std::isfinite(c.cx) ||
      !std::isfinite(c.cy))
    fail(path, where + ": fx and fy must be positive, and fx, fy, cx, cy finite");
  return c;
}

Json cameraJson(const Camera& c) {
  return {{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}, {"width", c.width}, {"height", c.height}};
}

FrameCloud loadFrame(const std::string& path, const Camera& camera) {
  if (isImageSpec(path)) return loadImageFrame(parseSourceSpec(path));
  if (!std::filesystem::exists(path)) fail(path, "no such point cloud file");
  // PCL 1.13's reader trusts the header (it reads past its buffer, or makes
  // up points, when the header lies): check the whole file first.
  // the file's bytes and their decompression, in buffers kept per thread: a
  // live frame's read then touches no fresh pages (they are mmapped, so
  // page-faulted anew, when allocated per frame: StageCli's M_MMAP_THRESHOLD)
  thread_local std::string bytes;
  thread_local std::vector<char> decoded;
  const PcdInfo info = checkPcd(path, bytes, &decoded);
  for (const char* axis : {"x", "y", "z"}) {
    const PcdField* f = info.field(axis);
    if (f && (f->type != 'F' || f->size != 4 || f->count != 1))
      fail(path, std::string("field '") + axis + "' is TYPE " + f->type + " SIZE " + std::to_string(f->size) +
                     " COUNT " + std::to_string(f->count) + " (semloc reads x y z as TYPE F SIZE 4 COUNT 1)");
  }
  for (const char* colour : {"rgb", "rgba"}) {
    const PcdField* f = info.field(colour);
    if (f && (f->type == 'I' || f->size != 4 || f->count != 1))
      fail(path, std::string("field '") + colour + "' is TYPE " + f->type + " SIZE " + std::to_string(f->size) +
                     " COUNT " + std::to_string(f->count) + " (semloc reads colour as TYPE U or F, SIZE 4, COUNT 1)");
  }
  bool has_x = false, has_y = false, has_z = false, has_color = false;
  for (const auto& f : info.fields) {
    has_x |= f.name == "x";
    has_y |= f.name == "y";
    has_z |= f.name == "z";
    has_color |= f.name == "rgb" || f.name == "rgba";
  }
  if (!has_x || !has_y || !has_z) fail(path, "PCD has no x y z fields");
  // the cloud of this thread's previous frame when nobody holds it any more
  // (a live frame, or a batch frame once described): its pages are reused
  thread_local std::shared_ptr<Cloud> spare;
  auto cloud = reuseSpare(spare);
  if (info.data == "ascii") {  // PCL's own parser: its number syntax is the reference
    spare = cloud = std::make_shared<Cloud>();  // fresh: fromPCLPointCloud2 keeps the unmapped fields it finds
    pcl::PCLPointCloud2 blob;
    pcl::PCDReader reader;
    if (reader.read(path, blob) < 0) fail(path, "cannot read as a PCD file");
    pcl::fromPCLPointCloud2(blob, *cloud);
  } else {  // checked above: the bytes are all there
    const bool by_field = info.data == "binary_compressed";
    unpackPcd(info, by_field ? decoded.data() : bytes.data() + info.data_offset, by_field, *cloud);
  }
  if (cloud->empty()) fail(path, "point cloud is empty");
  FrameCloud f;
  f.path = path;
  f.has_color = has_color;
  f.camera = camera.scaledTo(static_cast<int>(cloud->width), static_cast<int>(cloud->height));
  f.cloud = cloud;
  return f;
}

std::size_t countFinite(const Cloud& cloud) {
  std::size_t n = 0;
  for (const auto& p : cloud.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) ++n;
  return n;
}

}  // namespace semloc
