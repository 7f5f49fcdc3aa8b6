// Makefile.pipeline on a real SLURM: tools/slurm-local starts a one-node
// cluster (munge, MariaDB, slurmdbd, slurmctld, slurmd) in a temporary
// folder; the demo run with SHARDS=4 -j4 RUN='$(SRUN)' writes every artifact
// byte for byte as a plain local run does, and sacct saw one COMPLETED job per
// stage command Make ran (34: detect, describe and encode in 4 shards and a
// merge per sequence, then cluster, train, classify and score). Skipped, saying why, where SLURM is not installed
// (tools/install-deps --with-slurm) or the test is not root.
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <sstream>
#include <thread>

#include "test_support.hpp"

using namespace semloc::test;

namespace {

const char* kDemo = "--width 96 --height 72 --frames 40 --seed 5";

/// Lines of `s` that start with `prefix`.
std::vector<std::string> linesStartingWith(const std::string& s, const std::string& prefix) {
  std::vector<std::string> v;
  std::istringstream in(s);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(prefix, 0) == 0) v.push_back(line);
  return v;
}

}  // namespace

TEST(Slurm, ShardedDemoThroughSrunEqualsALocalRunByteForByte) {
  TempDir d("slurm");
  const std::string tool = sourceDir() + "/tools/slurm-local";
  const std::string dir = d / "cluster";
  auto start = run(tool + " start --dir " + dir);
  if (start.exit_code == 77) GTEST_SKIP() << "no one-node SLURM on this machine: " << start.output;
  struct Stop {
    std::string cmd;
    ~Stop() { run(cmd); }
  } stop{tool + " stop --dir " + dir};
  ASSERT_EQ(start.exit_code, 0) << start.output;
  const std::string env = "eval \"$(" + tool + " env --dir " + dir + ")\" && ";

  TempDir local("slurm-local"), cluster("slurm-jobs");
  auto a = run(makePipeline(local, kDemo, "THREADS=1"));
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const auto t0 = std::chrono::steady_clock::now();
  auto b = run(env + makePipeline(cluster, kDemo, "SHARDS=4 -j4 THREADS=1 RUN='$(SRUN)'"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(b.exit_code, 0) << b.output;
  const auto jobs = linesStartingWith(b.output, "srun --job-name=semloc-");
  std::cout << "make SHARDS=4 -j4 RUN='$(SRUN)': " << jobs.size() << " srun jobs in " << seconds << " s\n";
  // detect, describe and encode: 4 shards and a merge per sequence; then
  // cluster, train, classify, score
  EXPECT_EQ(jobs.size(), 3u * (4 + 1) * 2 + 1 + 1 + 1 + 1) << b.output;

  const auto diff = treeDifferences(local / "work", cluster / "work");
  std::string listed;
  for (const auto& x : diff) listed += x + "\n";
  EXPECT_TRUE(diff.empty()) << listed;
  std::size_t compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(local / "work"))
    compared += e.is_regular_file() && e.path().extension() == ".h5";
  std::cout << "identical bytes: " << compared << " HDF5 artifacts (and every other file of work/) of the local run\n";

  // every job in the accounting, COMPLETED with exit 0 (it reaches slurmdbd
  // shortly after the job ends)
  const std::string sacct = env + "sacct -X -n -P -a --starttime=now-1hour -o JobID,JobName,State,ExitCode,AllocCPUS,ReqMem,Elapsed";
  RunResult acct;
  std::size_t completed = 0;
  for (int i = 0; i < 60; ++i) {
    acct = run(sacct);
    completed = 0;
    for (const auto& l : linesStartingWith(acct.output, ""))
      completed += l.find("|semloc-") != std::string::npos && l.find("|COMPLETED|0:0|") != std::string::npos;
    if (completed >= jobs.size()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  std::cout << "sacct -X (JobID|JobName|State|ExitCode|AllocCPUS|ReqMem|Elapsed):\n" << acct.output;
  EXPECT_EQ(acct.exit_code, 0) << acct.output;
  EXPECT_EQ(completed, jobs.size()) << acct.output;
  EXPECT_EQ(countOf(acct.output, "|semloc-detect|COMPLETED|0:0|"), 8u) << acct.output;
  EXPECT_EQ(countOf(acct.output, "|semloc-merge|COMPLETED|0:0|"), 6u) << acct.output;
  EXPECT_EQ(countOf(acct.output, "|semloc-encode|COMPLETED|0:0|"), 8u) << acct.output;
}
