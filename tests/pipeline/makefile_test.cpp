// The real Makefile.pipeline and the real executables on a tiny synthetic
// building: accuracy above chance, staleness, determinism across thread
// counts, h5dump reads every artifact.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include "test_support.hpp"

using namespace semloc::test;

namespace {

const char* kDemo = "--width 96 --height 72 --frames 60 --seed 3";

std::string makeCmd(const TempDir& d, const std::string& args) { return makePipeline(d, kDemo, "" + args); }

/// Stage executables a `make -n` would run, in order.
std::vector<std::string> plannedStages(const TempDir& d, const std::string& args) {
  auto r = run(makeCmd(d, "-n " + args));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return stagesPlanned(r.output);
}

std::map<std::string, fs::file_time_type> mtimes(const fs::path& root) {
  std::map<std::string, fs::file_time_type> m;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().extension() == ".h5")
      m[fs::relative(e.path(), root).string()] = e.last_write_time();
  return m;
}

const std::string kReport = "work/runs/demo/us/fpfh/dict-train-k50/svm/report-test/report.json";

class Pipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("pipeline");
    auto r = run(makeCmd(*dir_, "THREADS=2"));
    first_output_ = new std::string(r.output);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete first_output_;
  }
  static TempDir* dir_;
  static std::string* first_output_;  // of the first, full run
};
TempDir* Pipeline::dir_ = nullptr;
std::string* Pipeline::first_output_ = nullptr;

}  // namespace

TEST_F(Pipeline, FullRunScoresClearlyAboveChance) {
  auto report = nlohmann::json::parse(readText(*dir_ / kReport));
  std::size_t classes = report["classes"].size();
  ASSERT_EQ(classes, 10u);
  // majority-class rate of the test sequence
  std::uint64_t n = report["n_frames"], majority = 0;
  for (const auto& c : report["per_class"]) majority = std::max<std::uint64_t>(majority, c["support"]);
  double acc = report["accuracy"], bal = report["balanced_accuracy"];
  std::cout << "accuracy " << acc << ", balanced " << bal << ", majority rate " << double(majority) / n << "\n";
  EXPECT_GT(acc, 2.5 / classes) << "accuracy not clearly above chance";
  EXPECT_GT(bal, 1.5 / classes) << "balanced accuracy not above chance";
  EXPECT_TRUE(fs::exists(*dir_ / "work/runs/demo/us/fpfh/dict-train-k50/svm/report-test/report.md"));
  EXPECT_TRUE(fs::exists(*dir_ / "work/runs/demo/us/fpfh/dict-train-k50/svm/report-test/confusion.svg"));
}

// score draws the walk and the words per room of every run: the training
// histograms (a fused feature's first part's) and, smoothed, the unsmoothed
// predictions are its inputs
TEST_F(Pipeline, ReportsDrawTheWalkAndTheWords) {
  const fs::path dir = *dir_ / "work/runs/demo/us/fpfh/dict-train-k50/svm/report-test";
  const auto j = nlohmann::json::parse(readText(dir / "report.json"));
  EXPECT_EQ(j["figures"], nlohmann::json({"confusion.svg", "timeline.svg", "words.svg"}));
  for (const char* f : {"timeline.svg", "words.svg"}) EXPECT_EQ(xmlProblem(readText(dir / f)), "") << f;
  EXPECT_EQ(j["separating_words"]["histograms"]["path"], "work/runs/demo/us/fpfh/dict-train-k50/histograms-train.h5");
  EXPECT_EQ(j["separating_words"]["dims"], 50);
  EXPECT_EQ(j["timeline"]["raw_predictions"], nullptr);
  EXPECT_EQ(j["timeline"]["errors"], j["n_frames"].get<int>() - j["correct"].get<int>());
  const std::string md = readText(dir / "report.md");
  EXPECT_NE(md.find("![timeline](timeline.svg)"), std::string::npos);
  EXPECT_NE(md.find("| 1 | "), std::string::npos) << "the most separating words\n" << md;

  auto r = run(makeCmd(*dir_, "-n SMOOTH=hmm"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(stagesPlanned(r.output), (std::vector<std::string>{"smooth", "score"})) << r.output;
  const std::regex smoothed(
      R"(score --predictions work/runs/demo/us/fpfh/dict-train-k50/svm/smooth-hmm/predictions-test\.h5 )"
      R"(--raw-predictions work/runs/demo/us/fpfh/dict-train-k50/svm/predictions-test\.h5 )"
      R"(--train-histograms work/runs/demo/us/fpfh/dict-train-k50/histograms-train\.h5 )"
      R"(--out-dir work/runs/demo/us/fpfh/dict-train-k50/svm/smooth-hmm/report-test )");
  EXPECT_TRUE(std::regex_search(r.output, smoothed)) << r.output;
  r = run(makeCmd(*dir_, "-n FEAT=shot+fpfh DICT=50"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::regex fused(R"(score --predictions \S*/us/shot\+fpfh/dict-train-k50/svm/predictions-test\.h5 )"
                         R"(--train-histograms \S*/us/shot/dict-train-k50/histograms-train\.h5 --out-dir )");
  EXPECT_TRUE(std::regex_search(r.output, fused)) << r.output;
}

TEST_F(Pipeline, UpToDateRunPlansNothing) {
  EXPECT_TRUE(plannedStages(*dir_, "").empty());
  EXPECT_EQ(run(makeCmd(*dir_, "-q work/runs/demo/us/fpfh/dict-train-k50/svm/report-test/report.json")).exit_code, 0);
}

TEST_F(Pipeline, QuestionModeOnTheDefaultGoal) {
  // `all` is phony: with a recipe, make -q would always call it stale
  auto r = run(makeCmd(*dir_, "-q"));
  EXPECT_EQ(r.exit_code, 0) << "everything is fresh\n" << r.output;
  EXPECT_EQ(r.output, "") << "make -q prints nothing";
  EXPECT_EQ(run(makeCmd(*dir_, "-q report")).exit_code, 0);
  EXPECT_EQ(run(makeCmd(*dir_, "-q DICT=33")).exit_code, 1) << "a new K is stale";
  EXPECT_EQ(run(makeCmd(*dir_, "-q TRAIN_OPTS_svm='--param cv_folds=4'")).exit_code, 1) << "a changed stamp is stale";
  EXPECT_EQ(run(makeCmd(*dir_, "-q")).exit_code, 0) << "-q wrote no stamp";
  EXPECT_FALSE(fs::exists(*dir_ / "work/runs/demo/us/fpfh/dict-train-k33"));
}

TEST_F(Pipeline, ReportPrintedOnce) {
  const std::string dir = "work/runs/demo/us/fpfh/dict-train-k50/svm/report-test";
  const std::string md = readText(*dir_ / (dir + "/report.md"));
  const std::string title = md.substr(0, md.find('\n'));
  ASSERT_FALSE(title.empty());
  EXPECT_EQ(countOf(*first_output_, title), 1u) << *first_output_;
  // score's own line: the accuracy and where the report is
  std::smatch m;
  ASSERT_TRUE(std::regex_search(*first_output_, m, std::regex("score: accuracy [0-9.]+.* on [0-9]+ frames; report: ([^ ]+)")))
      << *first_output_;
  EXPECT_EQ(m[1].str(), dir + "/report.md");
  // nothing to do: printed once as well
  auto r = run(makeCmd(*dir_, ""));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(countOf(r.output, title), 1u) << r.output;
  // score run by hand tells the accuracy and where the report is, without the report itself
  TempDir out("score-by-hand");
  r = run(bin("score") + " --predictions " + *dir_ / "work/runs/demo/us/fpfh/dict-train-k50/svm/predictions-test.h5" +
          " --out-dir " + out / "r");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("score: accuracy "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(out / "r/report.md"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("| "), std::string::npos) << "no Markdown table on stdout\n" << r.output;
}

TEST_F(Pipeline, ScoreWritesReportJsonLast) {
  // report.json is Make's target: when a sibling cannot be written, it must not be there
  for (const char* sibling : {"report.md", "confusion.svg", "timeline.svg"}) {
    TempDir out("score-order");
    fs::create_directories(out.path() / "r" / sibling / "blocker");  // a folder where the file should go
    auto r = run(bin("score") + " --predictions " +
                 *dir_ / "work/runs/demo/us/fpfh/dict-train-k50/svm/predictions-test.h5" + " --out-dir " + out / "r");
    EXPECT_NE(r.exit_code, 0) << sibling << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out.path() / "r/report.json")) << "report.json written before " << sibling;
  }
}

TEST_F(Pipeline, NewDictSizeRerunsClusterToScoreOnly) {
  auto planned = plannedStages(*dir_, "DICT=20");
  std::set<std::string> kinds(planned.begin(), planned.end());
  EXPECT_EQ(kinds, (std::set<std::string>{"cluster", "encode", "train", "classify", "score"}));
  auto before = mtimes(*dir_ / "work/runs");
  auto r = run(makeCmd(*dir_, "DICT=20"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto after = mtimes(*dir_ / "work/runs");
  for (const auto& [path, t] : before) EXPECT_EQ(after.at(path), t) << path << " was rewritten";
  EXPECT_TRUE(fs::exists(*dir_ / "work/runs/demo/us/fpfh/dict-train-k20/svm/report-test/report.json"));
  EXPECT_TRUE(fs::exists(*dir_ / kReport)) << "DICT=50 result must be kept";
  EXPECT_TRUE(plannedStages(*dir_, "DICT=20").empty());
  EXPECT_TRUE(plannedStages(*dir_, "").empty());
}

// Another encoding or pyramid of the same dictionary: encode onward, in
// folders of their own; the bow run and its dictionary stay as they are.
TEST_F(Pipeline, NewEncodingRerunsEncodeToScoreOnly) {
  auto planned = plannedStages(*dir_, "ENC=soft PYR=spm");
  std::set<std::string> kinds(planned.begin(), planned.end());
  EXPECT_EQ(kinds, (std::set<std::string>{"encode", "train", "classify", "score"}));
  auto before = mtimes(*dir_ / "work/runs");
  auto r = run(makeCmd(*dir_, "ENC=soft PYR=spm"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto after = mtimes(*dir_ / "work/runs");
  for (const auto& [path, t] : before) EXPECT_EQ(after.at(path), t) << path << " was rewritten";
  const fs::path rep = *dir_ / "work/runs/demo/us/fpfh/dict-train-k50/enc-soft/pyr-spm/svm/report-test/report.json";
  ASSERT_TRUE(fs::exists(rep));
  const auto j = nlohmann::json::parse(readText(rep.string()));
  EXPECT_EQ(j["run"]["encoding"], "soft");
  EXPECT_EQ(j["run"]["pyramid"], "spm");
  EXPECT_TRUE(plannedStages(*dir_, "ENC=soft PYR=spm").empty());
  EXPECT_TRUE(plannedStages(*dir_, "").empty());
}

// FEAT=a+b: each part's detect..encode once (the fpfh part is the run of
// before, already done), one train and one classify over both parts'
// histograms in the fused feature's folders.
TEST_F(Pipeline, FusedFeatureTrainsOnEveryPartsHistograms) {
  auto r = run(makeCmd(*dir_, "-n FEAT=fpfh+shot"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto planned = stagesPlanned(r.output);
  EXPECT_EQ(std::count(planned.begin(), planned.end(), "train"), 1) << r.output;
  EXPECT_EQ(std::count(planned.begin(), planned.end(), "describe"), 2) << r.output;  // shot, train and test
  EXPECT_EQ(std::count(planned.begin(), planned.end(), "cluster"), 1) << r.output;   // shot's
  const std::regex train(R"(train .*--histograms \S*/us/fpfh/dict-train-k50/histograms-train\.h5 --histograms )"
                         R"(\S*/us/shot/dict-train-k50/histograms-train\.h5 .*--out \S*/us/fpfh\+shot/dict-train-k50/svm/model\.h5)");
  EXPECT_TRUE(std::regex_search(r.output, train)) << r.output;
  auto full = run(makeCmd(*dir_, "FEAT=fpfh+shot"));
  ASSERT_EQ(full.exit_code, 0) << full.output;
  EXPECT_TRUE(fs::exists(*dir_ / "work/runs/demo/us/fpfh+shot/dict-train-k50/svm/report-test/report.json"));
  EXPECT_TRUE(plannedStages(*dir_, "FEAT=fpfh+shot").empty());
}

TEST_F(Pipeline, DictMustBeAPlainDecimal) {
  for (const char* v : {"DICT=050", "DICT=0x32", "GRID_DICTS='25 050'"}) {
    auto r = run(makeCmd(*dir_, std::string("-n ") + v + " 2>&1"));
    EXPECT_NE(r.exit_code, 0) << v << "\n" << r.output;
    EXPECT_NE(r.output.find("expected a positive decimal integer without leading zeros"), std::string::npos)
        << r.output;
  }
  EXPECT_FALSE(fs::exists(*dir_ / "work/runs/demo/us/fpfh/dict-train-k050"));
}

TEST_F(Pipeline, ChangedOptionsRerunOnlyWhatDependsOnThem) {
  // a describe option: describe and everything after it, not detect
  auto planned = plannedStages(*dir_, "DESCRIBE_OPTS='--param radius=0.06'");
  std::set<std::string> kinds(planned.begin(), planned.end());
  EXPECT_EQ(kinds, (std::set<std::string>{"describe", "cluster", "encode", "train", "classify", "score"}));
  // a dry run writes no stamp: the defaults are still up to date
  EXPECT_TRUE(plannedStages(*dir_, "").empty());
  // a classifier option reruns train.. only
  planned = plannedStages(*dir_, "TRAIN_OPTS_svm='--param cv_folds=3'");
  kinds = std::set<std::string>(planned.begin(), planned.end());
  EXPECT_EQ(kinds, (std::set<std::string>{"train", "classify", "score"}));
  // really changing an option, then going back, reruns twice; detect never
  auto before = mtimes(*dir_ / "work/runs");
  ASSERT_EQ(run(makeCmd(*dir_, "TRAIN_OPTS_svm='--param cv_folds=3'")).exit_code, 0);
  EXPECT_TRUE(plannedStages(*dir_, "TRAIN_OPTS_svm='--param cv_folds=3'").empty());
  planned = plannedStages(*dir_, "");
  kinds = std::set<std::string>(planned.begin(), planned.end());
  EXPECT_EQ(kinds, (std::set<std::string>{"train", "classify", "score"}));
  ASSERT_EQ(run(makeCmd(*dir_, "")).exit_code, 0);
  EXPECT_TRUE(plannedStages(*dir_, "").empty());
  auto after = mtimes(*dir_ / "work/runs");
  EXPECT_EQ(after.at("demo/us/keypoints-train.h5"), before.at("demo/us/keypoints-train.h5"));
  EXPECT_EQ(after.at("demo/us/fpfh/descriptors-train.h5"), before.at("demo/us/fpfh/descriptors-train.h5"));
}

TEST_F(Pipeline, TouchingOneTestCloudRerunsOnlyItsSequence) {
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  fs::last_write_time(*dir_ / "work/demo/test/0003.pcd", fs::file_time_type::clock::now());
  auto planned = plannedStages(*dir_, "");
  std::multiset<std::string> kinds(planned.begin(), planned.end());
  EXPECT_EQ(kinds.count("detect"), 1u);
  EXPECT_EQ(kinds.count("describe"), 1u);
  EXPECT_EQ(kinds.count("encode"), 1u);
  EXPECT_EQ(kinds.count("cluster"), 0u) << "the dictionary depends on the training sequence only";
  EXPECT_EQ(kinds.count("train"), 0u);
  EXPECT_EQ(kinds.count("classify"), 1u);
  EXPECT_EQ(kinds.count("score"), 1u);
  auto r = run(makeCmd(*dir_, "-n"));
  EXPECT_NE(r.output.find("--sequence test"), std::string::npos);
  EXPECT_EQ(r.output.find("--sequence train"), std::string::npos);
  ASSERT_EQ(run(makeCmd(*dir_, "")).exit_code, 0);
  EXPECT_TRUE(plannedStages(*dir_, "").empty());
}

TEST_F(Pipeline, H5dumpReadsEveryArtifact) {
  int count = 0;
  for (const auto& e : fs::recursive_directory_iterator(*dir_ / "work/runs")) {
    if (e.path().extension() != ".h5") continue;
    auto r = run("h5dump -H " + e.path().string() + " > /dev/null");
    EXPECT_EQ(r.exit_code, 0) << e.path() << "\n" << r.output;
    ++count;
  }
  // keypoints x2, descriptors x2, dictionary, histograms x2, model, predictions
  EXPECT_GE(count, 9);
  auto r = run("h5dump -a /semloc_artifact " + (*dir_ / "work/runs/demo/us/keypoints-train.h5"));
  EXPECT_NE(r.output.find("\"keypoints\""), std::string::npos) << r.output;
}

TEST(PipelineDeterminism, SameBytesWithOneAndTwoThreads) {
  TempDir a("det1"), b("det2");
  auto ra = run(makeCmd(a, "THREADS=1"));
  ASSERT_EQ(ra.exit_code, 0) << ra.output;
  auto rb = run(makeCmd(b, "THREADS=2"));
  ASSERT_EQ(rb.exit_code, 0) << rb.output;
  int compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(a / "work")) {
    if (!e.is_regular_file()) continue;
    if (e.path().filename() == "manifest.path") continue;  // the manifest's absolute path: differs
    auto rel = fs::relative(e.path(), a.path());
    ASSERT_TRUE(fs::exists(b.path() / rel)) << rel;
    EXPECT_TRUE(sameBytes(e.path().string(), (b.path() / rel).string())) << rel << " differs";
    ++compared;
  }
  EXPECT_GT(compared, 100);  // clouds, manifest, every artifact and the report
}
