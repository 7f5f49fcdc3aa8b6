// loadFrame's own PCD unpacking (binary and binary_compressed, in parallel
// point blocks) against PCL's reader: the same cloud, byte for byte, on every
// real Kinect frame and on files pcl::io writes in each encoding.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "semloc/cloud.hpp"
#include "semloc/error.hpp"
#include "test_support.hpp"

namespace {

using namespace semloc;
namespace fs = std::filesystem;

/// What loadFrame read before: PCL's reader and conversion.
Cloud pclCloud(const std::string& path) {
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  EXPECT_GE(reader.read(path, blob), 0) << path;
  Cloud c;
  pcl::fromPCLPointCloud2(blob, c);
  return c;
}

void expectSameCloud(const std::string& path) {
  const Cloud want = pclCloud(path);
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    const FrameCloud f = loadFrame(path);
    const Cloud& got = *f.cloud;
    ASSERT_EQ(got.width, want.width) << path;
    ASSERT_EQ(got.height, want.height) << path;
    ASSERT_EQ(got.size(), want.size()) << path;
    EXPECT_EQ(got.is_dense, want.is_dense) << path;
    // every byte of every point that has a value: x y z, the 1 after them, rgba
    // (the 12 bytes after rgba are padding PointXYZRGBA's constructor leaves as they are)
    constexpr std::size_t kValued = 5 * sizeof(float);
    std::size_t bad = want.size();
    for (std::size_t i = 0; i < want.size() && bad == want.size(); ++i)
      if (std::memcmp(&got[i], &want[i], kValued) != 0) bad = i;
    EXPECT_EQ(bad, want.size()) << path << " with " << threads << " thread(s): first different point";
  }
}

fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("semloc-cloud-read-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

/// A crop of a real frame (NaNs kept) as point type P, with colour when P has it.
template <typename P>
pcl::PointCloud<P> cropAs(const Cloud& c, unsigned w, unsigned h, bool drop_nan) {
  pcl::PointCloud<P> out(w, h);
  for (unsigned v = 0; v < h; ++v)
    for (unsigned u = 0; u < w; ++u) {
      const PointT& s = c.at(200 + u, 150 + v);
      P& p = out.at(u, v);
      p.x = s.x;
      p.y = s.y;
      p.z = s.z;
      if (drop_nan && !std::isfinite(s.z)) p.x = p.y = p.z = 1.0f + 0.001f * float(u + v);
      if constexpr (pcl::traits::has_color_v<P>) p.rgba = s.rgba;
    }
  out.is_dense = drop_nan;
  return out;
}

}  // namespace

TEST(CloudRead, EveryKinectFrameEqualsPclsReader) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(SEMLOC_KINECT_DIR))
    if (e.path().extension() == ".pcd") {
      expectSameCloud(e.path().string());
      ++n;
    }
  EXPECT_GE(n, 7);
}

TEST(CloudRead, FilesPclWritesInEveryEncodingEqualPclsReader) {
  const Cloud office = pclCloud(std::string(SEMLOC_KINECT_DIR) + "/office1.pcd");
  pcl::PCDWriter w;
  int k = 0;
  for (bool dense : {false, true}) {
    const std::string tag = dense ? "dense" : "nan";
    const auto rgba = cropAs<pcl::PointXYZRGBA>(office, 97, 61, dense);
    const auto rgb = cropAs<pcl::PointXYZRGB>(office, 97, 61, dense);       // rgb float field
    const auto xyz = cropAs<pcl::PointXYZ>(office, 97, 61, dense);          // no colour
    const auto many = cropAs<pcl::PointXYZRGBNormal>(office, 97, 61, dense);  // more fields than semloc reads
    for (int enc = 0; enc < 3; ++enc) {
      auto save = [&](const std::string& name, const auto& cloud) {
        const std::string p = scratch(tag + "-" + name + "-" + std::to_string(enc) + ".pcd").string();
        if (enc == 0) w.writeASCII(p, cloud);
        else if (enc == 1) w.writeBinary(p, cloud);
        else w.writeBinaryCompressed(p, cloud);
        expectSameCloud(p);
        ++k;
      };
      save("xyzrgba", rgba);
      save("xyzrgb", rgb);
      save("xyz", xyz);
      save("xyzrgbnormal", many);
    }
  }
  EXPECT_EQ(k, 24);
  fs::remove_all(scratch("x").parent_path());
}

TEST(CloudRead, ABadCompressedBodyIsRefusedNamingTheFile) {
  const std::string src = std::string(SEMLOC_KINECT_DIR) + "/office1.pcd";
  const std::string p = scratch("flipped.pcd").string();
  std::string bytes = test::readText(src);
  const std::size_t body = bytes.find("DATA binary_compressed\n") + 23;
  bytes[body + 8 + 1000] = static_cast<char>(bytes[body + 8 + 1000] ^ 0xff);
  bytes.resize(bytes.size() - 5000);  // truncated too
  { std::ofstream(p, std::ios::binary) << bytes; }
  const std::string e = test::errorOf([&] { loadFrame(p); });
  EXPECT_NE(e.find(p), std::string::npos) << e;
  EXPECT_NE(e.find("binary_compressed"), std::string::npos) << e;
  fs::remove_all(scratch("x").parent_path());
}

// loadFrame reuses its thread's previous cloud once nobody holds it: every
// point is reset (a file without colour after one with colour reads as PCL's
// default colour), and a cloud still held is never overwritten.
TEST(CloudRead, AReusedCloudIsResetAndAHeldOneIsLeftAlone) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);  // one thread: its spare cloud
  const Cloud office = pclCloud(std::string(SEMLOC_KINECT_DIR) + "/office1.pcd");
  pcl::PCDWriter w;
  const std::string colour = scratch("colour.pcd").string(), plain = scratch("plain.pcd").string();
  w.writeBinaryCompressed(colour, cropAs<pcl::PointXYZRGBA>(office, 50, 40, false));
  w.writeBinary(plain, cropAs<pcl::PointXYZ>(office, 50, 40, false));
  const PointT* first = nullptr;
  {
    const FrameCloud f = loadFrame(colour);
    first = f.cloud->points.data();
  }
  const FrameCloud g = loadFrame(plain);  // the colour frame's cloud, reused
  EXPECT_EQ(g.cloud->points.data(), first);
  const Cloud want = pclCloud(plain);
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_EQ(std::memcmp(&(*g.cloud)[i], &want[i], 5 * sizeof(float)), 0) << "point " << i;
    ASSERT_EQ((*g.cloud)[i].rgba, PointT().rgba) << "point " << i;
  }
  const Cloud copy = *g.cloud;
  const FrameCloud h = loadFrame(colour);  // g still holds its cloud: a new one
  EXPECT_NE(h.cloud.get(), g.cloud.get());
  for (std::size_t i = 0; i < copy.size(); ++i)
    ASSERT_EQ(std::memcmp(&(*g.cloud)[i], &copy[i], 5 * sizeof(float)), 0) << "point " << i;
  fs::remove_all(scratch("x").parent_path());
}
