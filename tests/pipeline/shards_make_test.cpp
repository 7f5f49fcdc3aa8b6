// SHARDS=n on the real Makefile and executables, on a tiny synthetic building:
// every artifact is byte for byte the unsharded run's (local, global and
// harris3d runs), the merged run is up to date for any SHARDS once merged,
// and a run interrupted after some shards computes only the missing ones.
#include <gtest/gtest.h>

#include "test_support.hpp"

using namespace semloc::test;

namespace {

const char* kDemo = "--width 96 --height 72 --frames 40 --seed 5";

std::string joinedLines(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

}  // namespace

TEST(MakeShards, ShardedRunsWriteTheUnshardedArtifactsByteForByte) {
  TempDir whole("shards-whole"), sharded("shards-n");
  const std::string runs[] = {"THREADS=1", "FEAT=esf CLS=knn THREADS=1", "DET=harris3d FEAT=pfhrgb DICT=12 CLS=knn THREADS=1 DETECT_OPTS_harris3d='--param radius=0.06' "
                            "DESCRIBE_OPTS_pfhrgb='--param radius=0.08'"};
  for (const auto& r : runs) {
    auto a = run(makePipeline(whole, kDemo, r));
    ASSERT_EQ(a.exit_code, 0) << a.output;
    auto b = run(makePipeline(sharded, kDemo, r + " SHARDS=3 -j2"));
    ASSERT_EQ(b.exit_code, 0) << b.output;
    EXPECT_GE(countOf(b.output, "/bin/merge "), 2u) << r;
    EXPECT_GE(countOf(b.output, "--shard 2/3 "), 2u) << r;
  }
  const auto diff = treeDifferences(whole / "work", sharded / "work");
  EXPECT_TRUE(diff.empty()) << joinedLines(diff);
  // merged shards are removed; the run is up to date whatever SHARDS is
  for (const auto& e : fs::recursive_directory_iterator(sharded / "work"))
    EXPECT_FALSE(e.path().parent_path().filename() == "shards" && e.is_regular_file()) << e.path();
  for (const char* n : {"SHARDS=3", "SHARDS=1", "SHARDS=5"})
    EXPECT_TRUE(stagesPlanned(run(makePipeline(sharded, kDemo, std::string(n) + " -n")).output).empty()) << n;
}

TEST(MakeShards, AnInterruptedRunComputesOnlyTheMissingShards) {
  TempDir d("shards-resume");
  // as if the jobs of shards 0 and 2 of the training sequence's detect had
  // finished before the others were preempted
  const std::string s0 = "work/runs/demo/us/shards/keypoints-train.0of3.h5";
  const std::string s2 = "work/runs/demo/us/shards/keypoints-train.2of3.h5";
  auto first = run(makePipeline(d, kDemo, "SHARDS=3 KEEP_SHARDS=1 THREADS=1 " + s0 + " " + s2));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  auto plan = run(makePipeline(d, kDemo, "SHARDS=3 THREADS=1 -n"));
  ASSERT_EQ(plan.exit_code, 0) << plan.output;
  EXPECT_EQ(countOf(plan.output, "--shard 0/3 --out " + s0), 0u) << plan.output;
  EXPECT_EQ(countOf(plan.output, "--shard 2/3 --out " + s2), 0u) << plan.output;
  EXPECT_EQ(countOf(plan.output, "--shard 1/3 --out work/runs/demo/us/shards/keypoints-train.1of3.h5"), 1u)
      << plan.output;
  EXPECT_EQ(countOf(plan.output, "--shard 0/3 --out work/runs/demo/us/shards/keypoints-test.0of3.h5"), 1u)
      << plan.output;
  // and the finished run equals an unsharded one
  auto rest = run(makePipeline(d, kDemo, "SHARDS=3 THREADS=1"));
  ASSERT_EQ(rest.exit_code, 0) << rest.output;
  TempDir whole("shards-resume-whole");
  auto w = run(makePipeline(whole, kDemo, "THREADS=1"));
  ASSERT_EQ(w.exit_code, 0) << w.output;
  const auto diff = treeDifferences(whole / "work", d / "work");
  EXPECT_TRUE(diff.empty()) << joinedLines(diff);
}

TEST(MakeShards, StageOptionsRefuseBadShards) {
  TempDir d("shards-cli");
  auto r = run(makePipeline(d, kDemo, "SHARDS=0 -n"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("SHARDS=0"), std::string::npos) << r.output;
  for (const char* bad : {"--shard 3/3", "--shard 1/0", "--frames 5:2", "--shard 0/2 --frames 0:1", "--shard 010/20"}) {
    auto s = run(bin("detect") + " --manifest nowhere.json --sequence s " + bad + " --out " + (d / "k.h5"));
    EXPECT_EQ(s.exit_code, 2) << bad << "\n" << s.output;
    EXPECT_FALSE(fs::exists(d / "k.h5"));
  }
  auto m = run(bin("merge") + " --out " + (d / "m.h5") + " " + (d / "none.h5"));
  EXPECT_EQ(m.exit_code, 1) << m.output;
  EXPECT_NE(m.output.find("none.h5"), std::string::npos) << m.output;
  EXPECT_FALSE(fs::exists(d / "m.h5"));
}
