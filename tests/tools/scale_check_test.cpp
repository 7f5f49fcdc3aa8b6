// tools/scale-check run for real on two tiny synthetic buildings: it must
// finish, print one table per configuration with a row per stage, check the
// artifacts with h5dump and print the ViDRILO extrapolation. No number is
// asserted (it is a measurement).
#include <gtest/gtest.h>

#include <string>

#include "test_support.hpp"

namespace {

using namespace semloc::test;

TEST(ScaleCheck, TinyBuildingsPrintEveryStageAndTheExtrapolation) {
  TempDir dir("scale-check");
  // the build folder is the parent of bin/
  const std::string build = fs::path(bin("synth")).parent_path().parent_path().string();
  const std::string work = dir / "work";
  const std::string out = dir / "out.md";
  // stdout (the Markdown) to a file; run() captures stderr (progress): the
  // subshell keeps run()'s trailing 2>&1 from sending stderr to the file too
  const RunResult r = run("(" + sourceDir() + "/tools/scale-check --build '" + build + "' --work '" + work +
                          "' --sizes \"2 4\" --width 96 --height 72 --configs \"us:fpfh:8\" --threads 2 >'" + out + "')");
  const std::string md = fs::exists(out) ? readText(out) : "";
  ASSERT_EQ(r.exit_code, 0) << r.output << "\n--- stdout:\n" << md;

  EXPECT_NE(md.find("## us + fpfh, K = 8, svm"), std::string::npos) << md;
  EXPECT_NE(md.find("| stage | frames (2) | wall s (2) | CPU s (2) | peak RSS MB (2) | output MB (2) | frames (4) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| RSS slope MB/frame | wall ms/frame (4) |"), std::string::npos) << md;
  for (const char* stage : {"detect train", "detect test", "describe train", "describe test", "cluster train",
                            "encode train", "encode test", "train svm", "classify test", "score test"})
    EXPECT_EQ(countOf(md, std::string("\n| ") + stage + " | "), 1u) << stage << "\n" << md;

  EXPECT_EQ(countOf(md, "HDF5 artifacts readable by `h5dump -H`"), 2u) << md;
  EXPECT_NE(md.find("## Extrapolation to ViDRILO Sequences 1 + 2"), std::string::npos) << md;
  EXPECT_NE(md.find("\n| us:fpfh:8 | "), std::string::npos) << md;
  EXPECT_NE(md.find("Linear extrapolation from the larger size"), std::string::npos) << md;

  // without --keep only the logs stay
  EXPECT_FALSE(fs::exists(work + "/size-2/data")) << "artifacts kept without --keep";
  EXPECT_FALSE(fs::exists(work + "/size-4/runs")) << "artifacts kept without --keep";
  EXPECT_TRUE(fs::exists(work + "/logs/size-4-detect-us-train.log"));
}

}  // namespace
