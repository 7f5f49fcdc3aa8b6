// Two `make -f Makefile.pipeline` on the same WORK at once, with different
// options: the second waits for the first (a lock in WORK), and when both are
// done the stamps and the outputs agree with the options of the one that ran last.
#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <regex>
#include <thread>

#include "test_support.hpp"

using namespace semloc::test;

namespace {

const char* kDemo = "--width 96 --height 72 --frames 40 --seed 3";

std::string makeCmd(const TempDir& d, const std::string& args) { return makePipeline(d, kDemo, "THREADS=1 " + args); }

/// Stage executables a `make -n` would run, in order.
std::vector<std::string> plannedStages(const TempDir& d, const std::string& args) {
  auto r = run(makeCmd(d, "-n " + args));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return stagesPlanned(r.output);
}

/// describe's radius as recorded in the descriptors artifact (semloc_params)
std::string describedRadius(const TempDir& d, const std::string& seq) {
  auto r = run("h5dump -a /semloc_params " + d / ("work/runs/demo/us/fpfh/descriptors-" + seq + ".h5"));
  std::smatch m;
  if (!std::regex_search(r.output, m, std::regex(R"(\\?"radius\\?\":([0-9.]+))"))) return "?: " + r.output;
  return m[1].str();
}

}  // namespace

TEST(MakeConcurrent, SecondMakeWaitsAndBothEndConsistent) {
  TempDir d("make-concurrent");
  const std::string a = "DESCRIBE_OPTS='--param radius=0.07'", b = "DESCRIBE_OPTS='--param radius=0.04'";
  auto first = std::async(std::launch::async, [&] { return run(makeCmd(d, a)); });
  // let the first one take the lock (it is held from before the stamps are written)
  for (int i = 0; i < 100 && !fs::exists(d.path() / "work/.semloc.lock"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto second = run(makeCmd(d, b));
  auto ra = first.get();
  ASSERT_EQ(ra.exit_code, 0) << ra.output;
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_NE(second.output.find("waiting for the lock on WORK"), std::string::npos) << second.output;
  EXPECT_EQ(countOf(second.output, "waiting for the lock"), 1u);
  EXPECT_EQ(ra.output.find("waiting for the lock"), std::string::npos) << ra.output;
  // the second run's stamp and outputs agree, and nothing is stale for it
  EXPECT_EQ(readText(d / "work/runs/demo/us/fpfh/describe.opts"), "--param radius=0.04 \n");
  EXPECT_EQ(describedRadius(d, "train"), "0.04");
  EXPECT_EQ(describedRadius(d, "test"), "0.04");
  EXPECT_TRUE(plannedStages(d, b).empty());
  EXPECT_FALSE(plannedStages(d, a).empty());
}

TEST(MakeConcurrent, LockKeepsExitStatusDryRunsAndHelp) {
  TempDir d("make-lock");
  // a failing make reports failure through the lock
  auto r = run(makeCmd(d, "FEAT=nosuchfeature"));
  EXPECT_NE(r.exit_code, 0) << r.output;
  // help takes no lock and writes nothing
  r = run(makeCmd(d, "help"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("DICT = 50"), std::string::npos) << r.output;
  // a dry run waits for the lock too, then prints the plan
  fs::create_directories(d.path() / "work");
  auto holder = std::async(std::launch::async, [&] {
    return run("flock " + d / "work/.semloc.lock sleep 2");
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto t0 = std::chrono::steady_clock::now();
  r = run(makeCmd(d, "-n"));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  holder.get();
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GT(waited, 1.0) << r.output;
  EXPECT_EQ(countOf(r.output, "waiting for the lock on WORK"), 1u) << r.output;
  EXPECT_NE(r.output.find("/bin/detect "), std::string::npos) << r.output;
}
