// The run folder is named after the manifest's "name" (sanitized), DATANAME=
// overrides it, the demo stays runs/demo, and two manifests with the same name
// do not share a run folder silently.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using namespace semloc::test;

namespace {

std::string makeIn(const TempDir& d, const std::string& args) {
  return "cd " + d.path().string() + " && make -f " + sourceDir() + "/Makefile.pipeline BUILD=" +
         fs::path(SEMLOC_BIN_DIR).parent_path().string() + " SEMLOC_BUILD=0 WORK=work " + args;
}

/// a tiny synthetic dataset in d/<folder>, its manifest's "name" set to `name` (null: none)
std::string dataset(const TempDir& d, const std::string& folder, const nlohmann::json& name) {
  auto r = run(bin("synth") + " --out " + d / folder + " --width 64 --height 48 --frames 20 --seed 5");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const std::string path = d / (folder + "/manifest.json");
  auto m = nlohmann::json::parse(readText(path));
  if (name.is_null())
    m.erase("name");
  else
    m["name"] = name;
  writeText(path, m.dump(2));
  return folder + "/manifest.json";
}

}  // namespace

TEST(MakeDataName, RunFolderIsTheManifestsName) {
  TempDir d("make-dataname");
  const std::string a = dataset(d, "a", "Kitchen 2024/v1");
  const std::string clouds = "work/runs/Kitchen_2024_v1/clouds.mk";
  // a dry run names the folder too (it reads the name first: a Make restart)
  auto r = run(makeIn(d, "-n DATA=" + a));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--out work/runs/Kitchen_2024_v1/us/keypoints-train.h5"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d.path() / "work/runs/Kitchen_2024_v1/manifest.path")) << "a dry run claims nothing";
  r = run(makeIn(d, "DATA=" + a + " " + clouds));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(d.path() / clouds));
  EXPECT_EQ(readText(d / "work/runs/Kitchen_2024_v1/manifest.path"),
            fs::absolute(d.path() / a).lexically_normal().string() + "\n");
  // no "name": the manifest's folder
  const std::string b = dataset(d, "bfolder", nullptr);
  r = run(makeIn(d, "-n DATA=" + b));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("work/runs/bfolder/us/keypoints-train.h5"), std::string::npos) << r.output;
  // DATANAME= overrides, and is checked
  r = run(makeIn(d, "-n DATA=" + b + " DATANAME=mine"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("work/runs/mine/us/keypoints-train.h5"), std::string::npos) << r.output;
  r = run(makeIn(d, "-n DATA=" + b + " DATANAME=../x"));
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("DATANAME='../x'"), std::string::npos) << r.output;
  // the demo stays runs/demo
  r = run(makeIn(d, "-n DEMO_OPTS='--width 64 --height 48 --frames 20'"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--out work/runs/demo/us/keypoints-train.h5"), std::string::npos) << r.output;
}

TEST(MakeDataName, SameNameOfAnotherManifestIsAnError) {
  TempDir d("make-dataname-clash");
  const std::string a = dataset(d, "a", "site");
  const std::string b = dataset(d, "b", "site");
  auto r = run(makeIn(d, "DATA=" + a + " work/runs/site/clouds.mk"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const std::string flags : {"-n", "", "grid"}) {
    r = run(makeIn(d, flags + " DATA=" + b));
    EXPECT_NE(r.exit_code, 0) << flags << "\n" << r.output;
    EXPECT_NE(r.output.find("named 'site'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("DATANAME="), std::string::npos) << "tells the way out\n" << r.output;
    EXPECT_NE(r.output.find(fs::absolute(d.path() / a).lexically_normal().string()), std::string::npos) << r.output;
  }
  for (const auto& e : fs::recursive_directory_iterator(d.path() / "work/runs/site"))
    EXPECT_NE(e.path().extension(), ".h5") << e.path() << ": nothing runs for the second manifest";
  // with its own name it runs (a dry run here)
  r = run(makeIn(d, "-n DATA=" + b + " DATANAME=site-b"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // the same manifest again is fine
  r = run(makeIn(d, "-n DATA=" + a));
  EXPECT_EQ(r.exit_code, 0) << r.output;
}
