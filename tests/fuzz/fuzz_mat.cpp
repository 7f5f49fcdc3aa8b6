// Fuzz target "mat": any bytes as a MATLAB .mat file (v5, or v7.3 = HDF5),
// written to a scratch file (the importers take a path) and read by both .mat
// importers, importImageClef (the Configuration struct; its frame files found
// under a scratch root that holds the names the seeds use) and importNyuMat
// (split every 2nd scene), and as a v7.3 frame (index 0 of depths/images) by
// loadImageFrame. libmatio and HDF5 parse the container; semloc's code is what
// interprets the variables. Each may accept or throw semloc::Error.
#include <hdf5.h>
#include <matio.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_common.hpp"
#include "semloc/importers.hpp"
#include "semloc/rgbd.hpp"

namespace semloc::fuzz_mat {
inline void quiet(int, char*) {}

/// The scratch root: the frame files the seeds name (tests/fuzz/seedgen/seeds.cpp:
/// d1..d5.pcd, v1..v5.png), at the root and in every part's folder (trainingDepth/, ...).
inline std::string makeRoot() {
  namespace fs = std::filesystem;
  const fs::path root = semloc::fuzz::scratchFile("clef-root");
  for (const char* dir : {"", "trainingDepth", "trainingVisual", "validationDepth", "validationVisual", "testDepth",
                          "testVisual"})
    for (int i = 1; i <= 5; ++i)
      for (const char* ext : {".pcd", ".png"}) {
        fs::create_directories(root / dir);
        std::ofstream((root / dir / (std::string(ext[2] == 'c' ? "d" : "v") + std::to_string(i) + ext)).string()) << "x";
      }
  return root.string();
}
}  // namespace semloc::fuzz_mat

extern "C" int SEMLOC_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  static const std::string file = [] {
    Mat_LogInitFunc("semloc-fuzz", semloc::fuzz_mat::quiet);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return semloc::fuzz::scratchFile("in.mat");
  }();
  static const std::string root = semloc::fuzz_mat::makeRoot();
  semloc::fuzz::writeFile(file, data, size);
  semloc::ImportOptions o;
  o.manifest_dir = root;
  semloc::fuzz::rejecting([&] {
    const auto r = semloc::importImageClef(file, root, o);
    if (!r.manifest.is_object() || !r.manifest.contains("sequences")) __builtin_trap();
  });
  semloc::fuzz::rejecting([&] {
    const auto r = semloc::importNyuMat(file, 2, o);
    if (!r.manifest.is_object() || !r.manifest.contains("sequences")) __builtin_trap();
  });
  semloc::fuzz::rejecting([&] {
    semloc::ImageFrameSource s;
    s.mat = file;
    s.index = 0;
    s.encoding.kind = "metres";
    const semloc::FrameCloud f = semloc::loadImageFrame(s);
    if (!f.cloud || f.cloud->points.size() != static_cast<std::size_t>(f.cloud->width) * f.cloud->height)
      __builtin_trap();
  });
  return 0;
}
