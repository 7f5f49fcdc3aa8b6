// tools/check-rgbd: semloc's clouds of the real NYU, SUN and TUM sample frames
// (tests/data/rgbd) against Open3D's back-projection of the same images with
// each dataset's documented depth conversion: the same NaN points and
// coordinates within 1e-6 m, on every frame.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace {

using namespace semloc::test;

TEST(CheckRgbd, SemlocCloudsEqualOpen3dOnEveryRealSampleFrame) {
  TempDir d("check-rgbd");
  const RunResult r = run(sourceDir() + "/tools/check-rgbd --semloc-cloud " + bin("semloc-cloud") + " --data " +
                          sourceDir() + "/tests/data/rgbd --work " + d.path().string());
  if (r.exit_code == 77) GTEST_SKIP() << r.output;
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(countOf(r.output, " ok\n"), 8u) << r.output;
  EXPECT_NE(r.output.find("all 8 comparisons within 1e-06 m, same NaN points"), std::string::npos) << r.output;
  std::cout << r.output;
}

}  // namespace
