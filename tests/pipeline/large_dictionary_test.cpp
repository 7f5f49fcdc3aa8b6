// A dictionary of K = 4096 words (issue 21: K up to 4096) through the real
// Makefile: DICT=4096 passes Make's checks, cluster makes 4096 words from a
// training sequence of more than 4096 descriptors, encode writes histograms
// 4096 wide, and train, classify and score work on them, for svm and knn.
#include <gtest/gtest.h>

#include "semloc/schema.hpp"
#include "test_support.hpp"

using namespace semloc::test;

namespace {
const char* kDemo = "--width 80 --height 60 --frames 24 --seed 5";
}

TEST(LargeDictionary, FourThousandWordsThroughClusterEncodeTrainClassifyScore) {
  TempDir d("large-dict");
  const std::string run_dir = d / "work/runs/demo/us/fpfh/dict-train-k4096";
  for (const char* cls : {"knn", "svm"}) {
    auto r = run(makePipeline(d, kDemo, std::string("DICT=4096 CLUSTER_OPTS='--max-iterations 3 --max-samples 8000' CLS=") + cls));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::exists(run_dir + "/" + cls + "/report-test/report.json")) << r.output;
  }
  const auto dict = semloc::readDictionary(run_dir + "/dictionary.h5");
  EXPECT_EQ(dict.k, 4096u);
  EXPECT_GT(dict.samples, 4096u);  // at most 8000 (--max-samples)
  EXPECT_LE(dict.samples, 8000u);
  std::uint64_t members = 0, empty = 0;
  for (auto s : dict.cluster_size) {
    members += s;
    empty += s == 0;
  }
  EXPECT_EQ(members, dict.samples);
  EXPECT_EQ(empty, 0u) << "every word has a descriptor (empty clusters are refilled)";
  const auto h = semloc::readHistograms(run_dir + "/histograms-test.h5");
  EXPECT_EQ(h.histograms.cols, 4096u);
  EXPECT_GT(h.histograms.rows, 0u);
}
