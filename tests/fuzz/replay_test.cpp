// Replays tests/fuzz/corpus/<target>/ (seeds and every crash the fuzzers
// found, fixed since) through the fuzz targets' own sources, built here with
// the regular compiler and a plain driver: a fixed crash stays fixed. The
// targets run under libFuzzer with tools/fuzz (docs/fuzzing.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "test_support.hpp"

#define SEMLOC_FUZZ_ENTRY semloc_fuzz_pcd
#include "fuzz_pcd.cpp"
#undef SEMLOC_FUZZ_ENTRY
#define SEMLOC_FUZZ_ENTRY semloc_fuzz_manifest
#include "fuzz_manifest.cpp"
#undef SEMLOC_FUZZ_ENTRY
#define SEMLOC_FUZZ_ENTRY semloc_fuzz_csv
#include "fuzz_csv.cpp"
#undef SEMLOC_FUZZ_ENTRY
#define SEMLOC_FUZZ_ENTRY semloc_fuzz_h5
#include "fuzz_h5.cpp"
#undef SEMLOC_FUZZ_ENTRY
#define SEMLOC_FUZZ_ENTRY semloc_fuzz_matrix
#include "fuzz_matrix.cpp"
#undef SEMLOC_FUZZ_ENTRY
#define SEMLOC_FUZZ_ENTRY semloc_fuzz_image
#include "fuzz_image.cpp"
#undef SEMLOC_FUZZ_ENTRY
#define SEMLOC_FUZZ_ENTRY semloc_fuzz_tum
#include "fuzz_tum.cpp"
#undef SEMLOC_FUZZ_ENTRY
#define SEMLOC_FUZZ_ENTRY semloc_fuzz_sun
#include "fuzz_sun.cpp"
#undef SEMLOC_FUZZ_ENTRY
#define SEMLOC_FUZZ_ENTRY semloc_fuzz_spec
#include "fuzz_spec.cpp"
#undef SEMLOC_FUZZ_ENTRY
#define SEMLOC_FUZZ_ENTRY semloc_fuzz_mat
#include "fuzz_mat.cpp"
#undef SEMLOC_FUZZ_ENTRY

namespace {

namespace fs = std::filesystem;
using Entry = int (*)(const std::uint8_t*, std::size_t);

void replay(const std::string& target, Entry entry) {
  const fs::path dir = fs::path(semloc::test::sourceDir()) / "tests" / "fuzz" / "corpus" / target;
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty()) << "no corpus in " << dir;
  for (const auto& p : files) {
    std::ifstream in(p, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    SCOPED_TRACE(p.string());
    try {
      EXPECT_EQ(entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
    } catch (const std::exception& e) {
      ADD_FAILURE() << p << ": escaped the reader: " << e.what();
    } catch (...) {
      ADD_FAILURE() << p << ": escaped the reader: a non-std exception";
    }
  }
  std::cout << target << ": replayed " << files.size() << " inputs" << std::endl;
}

}  // namespace

TEST(FuzzReplay, Pcd) { replay("pcd", semloc_fuzz_pcd); }
TEST(FuzzReplay, Manifest) { replay("manifest", semloc_fuzz_manifest); }
TEST(FuzzReplay, Csv) { replay("csv", semloc_fuzz_csv); }
TEST(FuzzReplay, H5) { replay("h5", semloc_fuzz_h5); }
TEST(FuzzReplay, Matrix) { replay("matrix", semloc_fuzz_matrix); }
TEST(FuzzReplay, Image) { replay("image", semloc_fuzz_image); }
TEST(FuzzReplay, Tum) { replay("tum", semloc_fuzz_tum); }
TEST(FuzzReplay, Sun) { replay("sun", semloc_fuzz_sun); }
TEST(FuzzReplay, Spec) { replay("spec", semloc_fuzz_spec); }
TEST(FuzzReplay, Mat) { replay("mat", semloc_fuzz_mat); }
