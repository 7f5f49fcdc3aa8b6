// tools/bench-localize run for real, small: one configuration on the real
// Kinect frames, one pass over one room frame. It must finish, print the
// latency table with a row for 1 thread and one for 2, every step a number,
// and find the answers identical for both thread counts. No timing is
// asserted (it is a measurement).
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "test_support.hpp"

namespace {

using namespace semloc::test;

TEST(BenchLocalize, OneConfigurationPrintsTheSplitForOneAndTwoThreads) {
  TempDir dir("bench-localize");
  const std::string build = fs::path(bin("localize")).parent_path().parent_path().string();
  const std::string out = dir / "out.md";
  const RunResult r = run("(" + sourceDir() + "/tools/bench-localize --build '" + build + "' --work '" +
                          (dir / "work") + "' --kinect '" + kinectDir() +
                          "' --configs us:fpfh:10 --frames 1 --repeat 1 --threads 2 >'" + out + "')");
  const std::string md = fs::exists(out) ? readText(out) : "";
  ASSERT_EQ(r.exit_code, 0) << r.output << "\n--- stdout:\n" << md;
  EXPECT_NE(md.find("| configuration | threads | keypoints | read | normals | detect | describe | encode | classify | "
                    "smooth | **total** | slowest frame | wall/frame |"),
            std::string::npos)
      << md;
  // a row per thread count, every cell a number
  const std::regex row(R"(\| us \+ fpfh, K=10 \| ([12]) \| \d+ \| \d+ \| \d+ \| \d+ \| \d+ \| \d+ \| \d+ \| \d+ \| \*\*\d+\*\* \| [0-9.]+ \([^)]+\) \| \d+ \|)");
  std::size_t rows = 0;
  for (std::sregex_iterator it(md.begin(), md.end(), row), end; it != end; ++it) ++rows;
  EXPECT_EQ(rows, 2u) << md;
  EXPECT_NE(md.find("identical for 1 and 2 threads"), std::string::npos) << md;
}

}  // namespace
