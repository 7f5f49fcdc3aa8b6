#include "semloc/cloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "semloc/error.hpp"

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

FrameCloud loadFrame(const std::string& path, const Camera& camera) {
  if (!std::filesystem::exists(path)) fail(path, "no such point cloud file");
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  // PCL 1.13's reader can crash on a file that is not a PCD at all: check the
  // header ourselves first (FIELDS ... and a DATA line within the first lines).
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, "cannot open point cloud file");
    bool fields = false, data = false;
    std::string line;
    for (int i = 0; i < 64 && std::getline(in, line); ++i) {
      if (line.rfind("FIELDS ", 0) == 0) fields = true;
      if (line.rfind("DATA ", 0) == 0) {
        data = true;
        break;
      }
    }
    if (!fields || !data) fail(path, "not a PCD file (no FIELDS/DATA header)");
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = 0;
    unsigned int data_idx = 0;
    if (reader.readHeader(path, blob, origin, orientation, version, data_type, data_idx) < 0)
      fail(path, "bad PCD header");
  }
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
