// Paths Make cannot carry: a WORK, DATA, BUILD or GRID_OUT with whitespace or
// a character Make or its shell reads ( : # % $ ; quotes ...) is refused when
// the makefile is read, before anything runs or is deleted; a manifest whose
// cloud paths hold one is refused by semloc-clouds, naming the frame.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using namespace semloc::test;

namespace {

std::string makeIn(const TempDir& d, const std::string& args) {
  return "cd " + d.path().string() + " && make -f " + sourceDir() + "/Makefile.pipeline BUILD=" +
         fs::path(SEMLOC_BIN_DIR).parent_path().string() + " SEMLOC_BUILD=0 DEMO_OPTS='--width 64 --height 48 --frames 20' " +
         args;
}

std::string shellQuoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

TEST(MakeUnsafePaths, WorkWithASpaceDeletesNothing) {
  TempDir d("make-space");
  // empty: Make would read it as an (empty) included makefile and go on to the
  // stamp writer, which deleted it (rm -f <d>/x y/runs/...)
  writeText(d / "x", "");
  for (const std::string goal : {"", "-n", "grid", "clean-runs"}) {
    auto r = run(makeIn(d, "WORK='" + (d / "x y") + "' " + goal));
    EXPECT_NE(r.exit_code, 0) << goal << "\n" << r.output;
    EXPECT_NE(r.output.find("WORK='" + (d / "x y") + "' contains whitespace"), std::string::npos) << r.output;
    EXPECT_EQ(countOf(r.output, "\n"), 1u) << "one line\n" << r.output;
    ASSERT_TRUE(fs::exists(d.path() / "x")) << goal << ": the stamp writer deleted the first word's file";
  }
  EXPECT_FALSE(fs::exists(d.path() / "x y"));
  EXPECT_EQ(std::distance(fs::directory_iterator(d.path()), fs::directory_iterator{}), 1) << "nothing was created";
}

TEST(MakeUnsafePaths, EveryVariableAndCharacterIsNamed) {
  TempDir d("make-chars");
  struct Case { std::string var, value, what; };
  const std::vector<Case> cases = {
      {"WORK", "w:1", ":"},          {"WORK", "w%1", "%"},        {"WORK", "w;1", ";"},
      {"WORK", "w#1", "#"},          {"WORK", "it's", "'"},       {"WORK", "w\"1", "\""},
      {"WORK", "w$$1", "$"},         {"WORK", "w*", "*"},         {"DATA", "my:data/manifest.json", ":"},
      {"DATA", "a b/manifest.json", "whitespace"},               {"BUILD", "/tmp/b;x", ";"},
      {"GRID_OUT", "g(1)", "("},     {"WORK", "w,1", ","},        {"WORK", "w|1", "|"},
      {"WORK", "w\tx", "whitespace"}, {"WORK", "w`x`", "`"}};
  for (const auto& c : cases) {
    auto r = run(makeIn(d, shellQuoted(c.var + "=" + c.value) + " -n"));
    EXPECT_NE(r.exit_code, 0) << c.var << "=" << c.value << "\n" << r.output;
    EXPECT_NE(r.output.find(c.var + "='"), std::string::npos) << c.var << "=" << c.value << "\n" << r.output;
    if (c.what == "whitespace")
      EXPECT_NE(r.output.find("contains whitespace"), std::string::npos) << r.output;
    else
      EXPECT_NE(r.output.find("contains the character " + c.what + " "), std::string::npos) << c.value << "\n" << r.output;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(d.path()), fs::directory_iterator{}), 0) << "nothing was created";
  // a plain path still works
  EXPECT_EQ(run(makeIn(d, "WORK=w-1_ok.2 help")).exit_code, 0);
}

TEST(MakeUnsafePaths, SemlocCloudsNamesTheManifestAndTheFrame) {
  TempDir d("clouds-space");
  for (const std::string cloud : {"a b.pcd", "a:b.pcd", "a#b.pcd", "a$b.pcd", "a;b.pcd", "a'b.pcd"}) {
    nlohmann::json m = {{"semloc_manifest", 1},
                        {"classes", {{{"code", "CR"}}}},
                        {"sequences", {{"train", {{{"id", "f1"}, {"cloud", "ok.pcd"}, {"label", "CR"}},
                                                  {{"id", "frame7"}, {"cloud", cloud}, {"label", "CR"}}}}}}};
    writeText(d / "manifest.json", m.dump());
    auto r = run(bin("semloc-clouds") + " --manifest " + d / "manifest.json" + " --out " + d / "clouds.mk");
    EXPECT_NE(r.exit_code, 0) << cloud << "\n" << r.output;
    EXPECT_NE(r.output.find(d / "manifest.json"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("frame7"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("cannot carry"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d.path() / "clouds.mk"));
  }
}
