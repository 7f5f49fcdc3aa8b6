// tools/bench-shards run for real, small: the whole run and SHARDS=2 on a
// tiny demo, locally. It must finish, print the table with a number in every
// cell, and find the sharded artifacts identical to the whole run's. No
// timing is asserted (it is a measurement); the srun rows need a SLURM
// (tests/pipeline/slurm_test.cpp covers srun).
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "test_support.hpp"

namespace {

using namespace semloc::test;

TEST(BenchShards, WholeAndTwoShardsPrintTheirWallTimesAndIdenticalArtifacts) {
  TempDir dir("bench-shards");
  const std::string build = fs::path(bin("merge")).parent_path().parent_path().string();
  const std::string out = dir / "out.md";
  const RunResult r = run("(" + sourceDir() + "/tools/bench-shards --build '" + build + "' --work '" + (dir / "work") +
                          "' --demo '--width 64 --height 48 --frames 20 --seed 3' --shards 2 >'" + out + "')");
  const std::string md = fs::exists(out) ? readText(out) : "";
  ASSERT_EQ(r.exit_code, 0) << r.output << "\n--- stdout:\n" << md;
  EXPECT_TRUE(std::regex_search(md, std::regex(R"(\| whole \| THREADS=0 \| \d+ \| [0-9.]+ \| 1\.00 \| \(baseline\) \|)")))
      << md;
  EXPECT_TRUE(std::regex_search(
      md, std::regex(R"(\| shards 2 \| SHARDS=2 -j2 THREADS=1 \| \d+ \| [0-9.]+ \| [0-9.]+ \| yes \|)")))
      << md;
}

}  // namespace
