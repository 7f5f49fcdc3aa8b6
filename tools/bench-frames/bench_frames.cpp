// bench-frames: what a frame costs to read and turn into the organized cloud,
// as an image pair (depth + colour, the dataset's own files) against the same
// cloud as a PCD (the converted-once copy, written here as binary and as
// binary_compressed, the Kinect grabber's format): the median over --repeat
// reads of loadFrame, one thread, per real 640 x 480 sample frame of
// tests/data/rgbd, and the ratio image / PCD in the same run. A measurement:
// nothing is asserted.
//
//   bench-frames [--data tests/data/rgbd] [--repeat 30] [--work DIR] [--mat nyu.mat]
//
// --mat adds a row for frame 0 of a MATLAB v7.3 file in NYU's labelled layout
// (depths in metres, images), read by hyperslab as the stages read it.
#include <CLI/CLI.hpp>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "semloc/cloud.hpp"
#include "semloc/rgbd.hpp"

namespace fs = std::filesystem;

namespace {

double medianMs(const std::string& spec, int repeat) {
  std::vector<double> t;
  for (int i = 0; i < repeat; ++i) {
    const auto a = std::chrono::steady_clock::now();
    const auto f = semloc::loadFrame(spec);
    const auto b = std::chrono::steady_clock::now();
    if (f.cloud->empty()) throw std::runtime_error("empty cloud");
    t.push_back(std::chrono::duration<double, std::milli>(b - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = SEMLOC_SOURCE_DIR "/tests/data/rgbd", work, mat;
  int repeat = 30;
  CLI::App app{"bench-frames: read + cloud per frame, image pair vs PCD copy (median ms, one thread)", "bench-frames"};
  app.add_option("--data", data, "the real sample frames (tests/data/rgbd)")->capture_default_str();
  app.add_option("--repeat", repeat, "reads per frame and format")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--work", work, "folder for the PCD copies (default: a temporary one)");
  app.add_option("--mat", mat, "also time frame 0 of this v7.3 .mat (NYU's labelled layout)");
  CLI11_PARSE(app, argc, argv);
  if (work.empty()) work = (fs::temp_directory_path() / ("bench-frames-" + std::to_string(::getpid()))).string();
  fs::create_directories(work);
  struct Sample {
    std::string name, depth, color;
    semloc::DepthEncoding enc;
    std::string mat = "";
  };
  semloc::DepthEncoding tum, sun, nyu, mm;
  tum.depth_scale = 5000;
  sun.kind = "sun";
  nyu.kind = "nyu_raw";
  nyu.swap_bytes = true;
  const std::string o = data + "/open3d/", n = data + "/metric3d-nyu/";
  const std::vector<Sample> samples = {
      {"TUM (PNG 16 + PNG)", o + "TUM_depth.png", o + "TUM_color.png", tum},
      {"SUN (PNG 16 + JPEG)", o + "SUN_depth.png", o + "SUN_color.jpg", sun},
      {"NYU raw (PGM 16 + PPM)", o + "NYU_depth.pgm", o + "NYU_color.ppm", nyu},
      {"NYU mm (PNG 16 + JPEG)", n + "depth/sync_depth_00000.png", n + "rgb/rgb_00000.jpg", mm}};
  std::vector<Sample> all = samples;
  semloc::DepthEncoding metres;
  metres.kind = "metres";
  if (!mat.empty()) all.push_back({"NYU labelled .mat (v7.3) frame", "", "", metres, mat});
  std::printf("| frame (640 x 480) | image pair ms | PCD binary ms | PCD binary_compressed ms | image / binary | image / compressed |\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  double sum_ratio = 0;
  for (const auto& s : all) {
    semloc::ImageFrameSource src;
    src.depth = s.depth;
    src.color = s.color;
    src.mat = s.mat;
    src.index = s.mat.empty() ? -1 : 0;
    src.encoding = s.enc;
    const std::string spec = semloc::sourceSpec(src);
    const auto f = semloc::loadFrame(spec);
    const std::string stem = fs::path(src.file()).stem().string();
    const std::string bin = work + "/" + stem + "_binary.pcd", cmp = work + "/" + stem + "_compressed.pcd";
    pcl::io::savePCDFileBinary(bin, *f.cloud);
    pcl::io::savePCDFileBinaryCompressed(cmp, *f.cloud);
    medianMs(spec, 2);  // warm the page cache
    const double ti = medianMs(spec, repeat), tb = medianMs(bin, repeat), tc = medianMs(cmp, repeat);
    sum_ratio += ti / tc;
    std::printf("| %s | %.1f | %.1f | %.1f | %.2f | %.2f |\n", s.name.c_str(), ti, tb, tc, ti / tb, ti / tc);
  }
  std::printf("\nmean image / binary_compressed ratio: %.2f (%d reads each, median)\n", sum_ratio / all.size(), repeat);
  fs::remove_all(work);
  return 0;
}
