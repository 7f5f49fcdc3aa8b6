#include "semloc/cloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <filesystem>

#include "semloc/error.hpp"
#include "semloc/pcd_check.hpp"
#include "semloc/rgbd.hpp"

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
  const PcdInfo info = checkPcd(path);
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
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  if (reader.read(path, blob) < 0) fail(path, "cannot read as a PCD file");
  bool has_x = false, has_y = false, has_z = false, has_color = false;
  for (const auto& f : blob.fields) {
    has_x |= f.name == "x";
    has_y |= f.name == "y";
    has_z |= f.name == "z";
    has_color |= f.name == "rgb" || f.name == "rgba";
  }
  if (!has_x || !has_y || !has_z) fail(path, "PCD has no x y z fields");
  auto cloud = std::make_shared<Cloud>();
  pcl::fromPCLPointCloud2(blob, *cloud);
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
