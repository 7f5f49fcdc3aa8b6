// tools/bench-kmeans run for real, small: its synthetic sample (a Gaussian
// mixture), semloc's k-means, scikit-learn's and faiss's on it. It must
// print a row per method with a number in every cell; semloc's inertia as
// the script evaluates it (float64, for every method the same code) must
// agree with the one kmeans() reports (sums of exact float32 distances), and
// be within 5 % of scikit-learn's (the same algorithm, another random stream).
// No timing is asserted (it is a measurement). Skipped with a message when
// scikit-learn is missing; the faiss row only when the build found faiss.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include "test_support.hpp"

namespace {

using namespace semloc::test;

// the number in column `col` (0-based, after the method's name) of the table row of `method`, or NaN
double cell(const std::string& md, const std::string& method, int col) {
  std::smatch m;
  const std::regex row("\\| " + method + " \\|([^\\n]*)\\|\\n");
  if (!std::regex_search(md, m, row)) return std::nan("");
  std::string rest = m[1].str();
  for (int c = 0;; ++c) {
    const auto bar = rest.find('|');
    const std::string v = rest.substr(0, bar);
    if (c == col) {
      try {
        return std::stod(v);
      } catch (...) {
        return std::nan("");
      }
    }
    if (bar == std::string::npos) return std::nan("");
    rest = rest.substr(bar + 1);
  }
}

TEST(BenchKMeans, SmallSamplePrintsEveryMethodAndTheSameInertiaForSemloc) {
  TempDir dir("bench-kmeans");
  const std::string build = fs::path(bin("bench-kmeans-run")).parent_path().parent_path().string();
  const std::string out = dir / "out.md";
  const RunResult r = run("(" + sourceDir() + "/tools/bench-kmeans --build '" + build + "' --work '" + (dir / "work") +
                          "' --rows 6000 -k 24 >'" + out + "')");
  const std::string md = fs::exists(out) ? readText(out) : "";
  ASSERT_EQ(r.exit_code, 0) << r.output << "\n--- stdout:\n" << md;
  if (md.find("sklearn: skipped") != std::string::npos)
    GTEST_SKIP() << "scikit-learn is not installed (tools/install-deps --with-bench):\n" << md;
  const std::string header =
      "| method | iterations | inertia (float64, one evaluation) | / sklearn's | wall s | / faiss's | cpu s | / faiss's |";
  ASSERT_NE(md.find(header), std::string::npos) << md;
  const bool faiss = md.find("faiss: skipped") == std::string::npos;
  if (!faiss) std::cout << "[ NOTE ] faiss row not checked: the build has no faiss\n";
  for (const std::string m : {"semloc", "sklearn", "faiss"}) {
    if (m == "faiss" && !faiss) continue;
    for (int c : {0, 1, 2, 3, 5}) EXPECT_TRUE(std::isfinite(cell(md, m, c))) << m << " column " << c << "\n" << md;
    if (faiss) EXPECT_TRUE(std::isfinite(cell(md, m, 4))) << m << "\n" << md;
  }
  EXPECT_EQ(cell(md, "sklearn", 2), 1.0) << md;
  // semloc's inertia: the script's float64 evaluation against kmeans()'s own
  std::smatch own;
  ASSERT_TRUE(std::regex_search(md, own, std::regex(R"(method semloc .* own_inertia ([0-9.e+]+))"))) << md;
  const double mine = std::stod(own[1].str()), evaluated = cell(md, "semloc", 1);
  EXPECT_NEAR(evaluated / mine, 1.0, 1e-6) << md;
  const double ratio = cell(md, "semloc", 2);
  EXPECT_GT(ratio, 0.95) << md;
  EXPECT_LT(ratio, 1.05) << md;
}

}  // namespace
