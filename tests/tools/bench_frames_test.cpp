// tools/bench-frames run for real, once per frame: it must finish and print a
// row per sample with a number in every cell. No timing is asserted.
#include <gtest/gtest.h>

#include <regex>

#include "test_support.hpp"

namespace {

using namespace semloc::test;

TEST(BenchFrames, PrintsARowPerSampleFrame) {
  TempDir d("bench-frames");
  const RunResult r = run(bin("bench-frames") + " --repeat 1 --work " + (d / "w"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::regex row(R"(\| [A-Za-z].*\) \| [0-9.]+ \| [0-9.]+ \| [0-9.]+ \| [0-9.]+ \| [0-9.]+ \|)");
  std::size_t rows = 0;
  for (std::sregex_iterator it(r.output.begin(), r.output.end(), row), end; it != end; ++it) ++rows;
  EXPECT_EQ(rows, 4u) << r.output;
}

}  // namespace
