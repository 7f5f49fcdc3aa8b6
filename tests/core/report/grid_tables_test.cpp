// The grid report's tables (semloc/grid_report.hpp) on hand-made report.json
// records: a report's cell is its run record, a gap, a run not computed.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "semloc/error.hpp"
#include "semloc/grid_report.hpp"
#include "test_support.hpp"

using semloc::Json;
using semloc::test::errorOf;
using semloc::test::TempDir;
using semloc::test::writeText;

namespace {

Json record(const std::string& det, const std::string& feat, long long k, const std::string& cls,
            const std::string& smooth = "none") {
  return {{"detector", det}, {"feature", feat},  {"k", k},        {"classifier", cls},
          {"smooth", smooth}, {"train", "train"}, {"test", "test"}};
}

Json report(const Json& run, double acc, double bal) {
  return {{"semloc_report", 1}, {"run", run}, {"accuracy", acc}, {"balanced_accuracy", bal}, {"n_frames", 50}};
}

/// dir/rel/report.json holding j; its path.
std::string put(const TempDir& d, const std::string& rel, const Json& j) {
  std::filesystem::create_directories(d / rel);
  writeText(d / (rel + "/report.json"), j.dump(2));
  return d / (rel + "/report.json");
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(GridTables, EntryComesFromTheRunRecord) {
  const auto e = semloc::gridEntryFromJson(report(record("us", "fpfh", 25, "knn", "hmm"), 0.7, 0.6), "a/b.json");
  EXPECT_EQ(e.file, "a/b.json");
  EXPECT_EQ(e.detector, "us");
  EXPECT_EQ(e.feature, "fpfh");
  EXPECT_EQ(e.k, 25);
  EXPECT_EQ(e.classifier, "knn");
  EXPECT_EQ(e.smooth, "hmm");
  EXPECT_FALSE(e.global);
  EXPECT_DOUBLE_EQ(e.accuracy, 0.7);
  EXPECT_EQ(e.balanced, 0.6);
  EXPECT_FALSE(e.gap);
  const auto g = semloc::gridEntryFromJson(report(record("none", "esf", 0, "svm"), 0.5, 0.4), "g.json");
  EXPECT_TRUE(g.global);
  EXPECT_EQ(g.detector, "none");
}

TEST(GridTables, BadRecordsNameTheFileAndTheKey) {
  const std::string no_run =
      errorOf([] { semloc::gridEntryFromJson(Json{{"accuracy", 0.5}}, "norun.json"); });
  EXPECT_TRUE(has(no_run, "norun.json: has no \"run\" record")) << no_run;
  Json r = record("us", "fpfh", 25, "svm");
  r["dataset"] = "x";
  const std::string unknown = errorOf([&] { semloc::gridEntryFromJson(report(r, 0.5, 0.5), "u.json"); });
  EXPECT_TRUE(has(unknown, "u.json: \"run\": unknown key \"dataset\"")) << unknown;
  r = record("us", "fpfh", 25, "svm");
  r["k"] = "25";  // the path's K as text is not a K
  const std::string k = errorOf([&] { semloc::gridEntryFromJson(report(r, 0.5, 0.5), "k.json"); });
  EXPECT_TRUE(has(k, "k.json: \"run\": \"k\" must be an integer")) << k;
  const std::string det = errorOf([] { semloc::gridEntryFromJson(report(record("", "fpfh", 25, "svm"), 0.5, 0.5), "d.json"); });
  EXPECT_TRUE(has(det, "d.json: run.detector is missing")) << det;
  const std::string acc = errorOf([] { semloc::gridEntryFromJson(report(record("us", "fpfh", 25, "svm"), 1.5, 0.5), "a.json"); });
  EXPECT_TRUE(has(acc, "a.json: accuracy outside [0, 1]")) << acc;
}

TEST(GridTables, ThePathDoesNotMakeTheCell) {
  // a report whose folders say harris3d/shot/K = 100/knn: the record says us/fpfh/25/svm
  TempDir d("grid-tables-path");
  const std::string f =
      put(d, "runs/demo/harris3d/shot/dict-train-k100/knn/smooth-hmm/report-test", report(record("us", "fpfh", 25, "svm"), 0.7, 0.6));
  const semloc::Grid g = semloc::collectGrid({f}, false, "");
  ASSERT_EQ(g.runs.size(), 1u);
  EXPECT_EQ(semloc::gridResultsCsv(g),
            "detector,feature,k,classifier,global,smooth,accuracy,balanced_accuracy,macro_f1,n_frames,cv_accuracy,"
            "cv_split,report,gap\n"
            "us,fpfh,25,svm,0,none,0.700000,0.600000,,50,,," + f + ",\n");
}

TEST(GridTables, RunsGapsAndRunsNotComputed) {
  TempDir d("grid-tables");
  const std::string runs = d / "runs/demo";
  const std::string ok = put(d, "runs/demo/us/fpfh/dict-train-k25/svm/report-test", report(record("us", "fpfh", 25, "svm"), 0.7, 0.6));
  const std::string hmm = put(d, "runs/demo/us/fpfh/dict-train-k25/svm/smooth-hmm/report-test",
                              report(record("us", "fpfh", 25, "svm", "hmm"), 0.8, 0.65));
  const std::string esf = put(d, "runs/demo/global/esf/fit-train/svm/report-test", report(record("none", "esf", 0, "svm"), 0.5, 0.4));
  // a gap: the K = 200 dictionary of narf narf could not be made
  std::filesystem::create_directories(runs + "/narf/narf/dict-train-k200");
  writeText(runs + "/narf/narf/dict-train-k200/dictionary.h5.gap", "132 descriptors < K = 200\n");
  const std::string gap = runs + "/narf/narf/dict-train-k200/svm/report-test/report.json";
  // a run not computed: no report, no .gap
  const std::string failed = runs + "/us/shot/dict-train-k25/svm/report-test/report.json";

  const std::vector<std::string> files = {esf, failed, hmm, gap, ok};
  // without missing_ok a missing report is an error naming it
  const std::string e = errorOf([&] { semloc::collectGrid(files, false, runs); });
  EXPECT_TRUE(has(e, "us/shot/dict-train-k25")) << e;

  const semloc::Grid g = semloc::collectGrid(files, true, runs);
  EXPECT_EQ(g.runs.size(), 2u);
  ASSERT_EQ(g.gaps.size(), 1u);
  EXPECT_EQ(g.gaps[0].detector, "narf");
  EXPECT_EQ(g.gaps[0].k, 200);
  EXPECT_EQ(g.cells.size(), 3u);
  EXPECT_EQ(g.smoothed.size(), 1u);
  EXPECT_EQ(g.missing, std::vector<std::string>{failed});

  EXPECT_EQ(semloc::gridResultsCsv(g),
            "detector,feature,k,classifier,global,smooth,accuracy,balanced_accuracy,macro_f1,n_frames,cv_accuracy,"
            "cv_split,report,gap\n"
            "narf,narf,200,svm,0,none,,,,,,," + gap + ",132 descriptors < K = 200\n"
            "us,fpfh,25,svm,0,none,0.700000,0.600000,,50,,," + ok + ",\n"
            "us,fpfh,25,svm,0,hmm,0.800000,0.650000,,50,,," + hmm + ",\n"
            "none,esf,0,svm,1,none,0.500000,0.400000,,50,,," + esf + ",\n");

  const std::string md = semloc::gridResultsMd(g, "T");
  EXPECT_EQ(md.rfind("# T\n\n2 runs, 1 gaps (runs the data cannot support; the cause is in the table). ", 0), 0u) << md;
  EXPECT_TRUE(has(md, "**1 runs could not be computed**")) << md;
  EXPECT_TRUE(has(md, "- `" + failed + "`\n")) << md;
  EXPECT_TRUE(has(md, "| Detector | Feature | K | Classifier | Accuracy | Balanced accuracy | Accuracy (hmm) | Balanced (hmm) |\n"))
      << md;
  EXPECT_TRUE(has(md, "| narf | narf | 200 | svm | \xE2\x80\x94 (132 descriptors < K = 200) | \xE2\x80\x93 | \xE2\x80\x93 | \xE2\x80\x93 |\n"))
      << md;
  EXPECT_TRUE(has(md, "| us | fpfh | 25 | svm | 0.7000 | 0.6000 | 0.8000 | 0.6500 |\n")) << md;
  EXPECT_TRUE(has(md, "| none | esf | global | svm | 0.5000 | 0.4000 | \xE2\x80\x93 | \xE2\x80\x93 |\n")) << md;
  EXPECT_TRUE(has(md, "Best accuracy: 0.7000 (us, fpfh, K = 25, svm)")) << md;

  // the figure: one panel (us x svm), esf as a reference line; the failed run is in no output
  const std::string svg = semloc::gridFigure(g, "T");
  EXPECT_EQ(semloc::test::xmlProblem(svg), "");
  EXPECT_TRUE(has(svg, "<g id=\"panel-us-svm\">")) << svg;
  EXPECT_TRUE(has(svg, ">esf (global)</text>"));
  EXPECT_FALSE(has(semloc::gridResultsCsv(g), "us,shot"));

  // the same cell twice (a report and a gap) is an error
  const std::string other = put(d, "elsewhere", report(record("narf", "narf", 200, "svm"), 0.3, 0.3));
  const std::string dup = errorOf([&] { semloc::collectGrid({ok, gap, other}, true, runs); });
  EXPECT_TRUE(has(dup, "same run (narf, narf, k = 200, svm)")) << dup;
}
