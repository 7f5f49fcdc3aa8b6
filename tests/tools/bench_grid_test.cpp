// tools/bench-grid run for real, tiny: one cell of the grid (us + fpfh, K = 10,
// knn, window smoothing) on two real Kinect frames, exact mode on office1 (the
// kd-tree normals of a frame_2012* frame cost half a minute), the learning
// stages on the smallest synthetic building at 64x48. It must finish,
// print the per-frame table and the bill, and the bill's arithmetic must hold:
// the describe column is the measured CPU per frame times ViDRILO's 6,968
// frames (from the measurements file the tool writes), every total is the sum
// of its column, a cell's total is the sum of its stages, and a cluster row's
// wall time is the larger of its two bounds. No timing is asserted.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

using namespace semloc::test;

std::vector<std::string> cellsOf(const std::string& line) {
  std::vector<std::string> v;
  std::stringstream ss(line);
  std::string c;
  std::getline(ss, c, '|');  // before the first '|'
  while (std::getline(ss, c, '|')) {
    const auto a = c.find_first_not_of(" *"), b = c.find_last_not_of(" *");
    v.push_back(a == std::string::npos ? "" : c.substr(a, b - a + 1));
  }
  if (!v.empty() && v.back().empty()) v.pop_back();
  return v;
}

double num(const std::string& s) { return s.empty() ? 0.0 : std::stod(s); }

TEST(BenchGrid, OneCellPrintsTheBillAndItsArithmeticHolds) {
  TempDir dir("bench-grid");
  const std::string build = fs::path(bin("describe")).parent_path().parent_path().string();
  const std::string out = dir / "out.md";
  const RunResult r = run("(" + sourceDir() + "/tools/bench-grid --build '" + build + "' --work '" + (dir / "work") +
                          "' --kinect '" + kinectDir() +
                          "' --real-frames 2 --no-synth --exact-frames 1 --dets us --feats fpfh --dicts 10"
                          " --classifiers knn --smooth window --global '' --learn-frames 44 --learn-size 64x48"
                          " --nodes '1 2'"
                          " --shards 2 >'" + out + "')");
  const std::string md = fs::exists(out) ? readText(out) : "";
  ASSERT_EQ(r.exit_code, 0) << r.output << "\n--- stdout:\n" << md;
  ASSERT_NE(md.find("## The bill from the real frames, ViDRILO Sequences 1 + 2 (6,968 frames)"), std::string::npos) << md;
  EXPECT_NE(md.find("Exact mode: fpfh: `--param surface_voxel=0 --normal-param normal_method=radius"), std::string::npos)
      << md;

  // the bill's table: header, the detect row, the cell, the total
  std::istringstream in(md);
  std::string line;
  std::vector<std::string> header;
  std::map<std::string, std::vector<std::string>> rows;
  std::vector<std::vector<std::string>> cluster_rows;
  bool in_bill = false, in_cluster = false;
  while (std::getline(in, line)) {
    if (line.rfind("| cell | detect |", 0) == 0) { header = cellsOf(line); in_bill = true; continue; }
    if (line.rfind("| nodes |", 0) == 0) { in_cluster = true; continue; }
    if (line.rfind("|", 0) != 0) { in_bill = in_cluster = false; continue; }
    if (line.rfind("|---", 0) == 0) continue;
    if (in_bill) rows[cellsOf(line)[0]] = cellsOf(line);
    if (in_cluster) cluster_rows.push_back(cellsOf(line));
  }
  ASSERT_FALSE(header.empty()) << md;
  ASSERT_TRUE(rows.count("detect us") && rows.count("us + fpfh") && rows.count("total")) << md;
  auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name << " in the bill";
    return std::size_t{0};
  };
  const std::vector<std::string> stages = {"detect", "describe", "cluster", "encode", "train", "classify", "smooth",
                                           "score"};
  const double tol = 0.011;  // hours printed with 2 decimals, two rows
  for (const auto& s : stages) {
    const std::size_t c = col(s);
    EXPECT_NEAR(num(rows["total"][c]), num(rows["detect us"][c]) + num(rows["us + fpfh"][c]), tol) << s << "\n" << md;
  }
  for (const std::string& name : {std::string("detect us"), std::string("us + fpfh"), std::string("total")}) {
    double sum = 0;
    for (const auto& s : stages) sum += num(rows[name][col(s)]);
    EXPECT_NEAR(num(rows[name][col("CPU h bounded")]), sum, 0.045) << name << "\n" << md;
  }
  EXPECT_NEAR(num(rows["total"][col("CPU h bounded")]),
              num(rows["detect us"][col("CPU h bounded")]) + num(rows["us + fpfh"][col("CPU h bounded")]), tol)
      << md;
  EXPECT_GT(num(rows["us + fpfh"][col("describe")]), 0.0) << md;
  // train measured at half and all of the learning building's training frames, priced at Sequence 1's
  EXPECT_TRUE(std::regex_search(
      md, std::regex(R"(\| knn \| 10 \| \d+, \d+ \| [0-9.]+, [0-9.]+ \| -?[0-9.]+ \([0-9.]+\) \| [0-9.]+ \| [0-9.]+x \| [0-9.]+ \| [0-9.]+x \|)")))
      << md;
  EXPECT_GT(num(rows["us + fpfh"][col("CPU h exact")]), 0.0) << md;

  // the describe column is the measured CPU per frame (1 thread) times 6,968 frames
  const std::string tsv = readText(dir / "work/measurements.tsv");
  const std::regex rec(R"(describe\treal\tus\tfpfh\tbounded\t1\t(\d+)\t([0-9.]+)\t)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(tsv, m, rec)) << tsv;
  EXPECT_EQ(m[1].str(), "2");
  const double expect_h = std::stod(m[2].str()) / 2.0 * 6968 / 3600;
  EXPECT_NEAR(num(rows["us + fpfh"][col("describe")]), expect_h, 0.0051) << md;

  // the cluster rows: one per node count, the wall the larger of its bounds
  ASSERT_EQ(cluster_rows.size(), 2u) << md;
  for (const auto& row : cluster_rows) {
    ASSERT_GE(row.size(), 5u);
    EXPECT_NEAR(num(row[4]), std::max(num(row[2]), num(row[3])), 0.0051) << md;
  }
  EXPECT_EQ(cluster_rows[0][1], "16");
  EXPECT_EQ(cluster_rows[1][1], "32");
  // the goal is judged, one way or the other
  EXPECT_TRUE(md.find("**Goal met**") != std::string::npos || md.find("**Goal missed**") != std::string::npos) << md;
}

}  // namespace
