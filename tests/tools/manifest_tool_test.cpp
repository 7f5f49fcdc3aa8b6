// semloc-manifest (tools/import/main.cpp, `semloc-import pcd` under its former
// name): what --merge does with the dataset name is what it echoes; an unknown
// label without --classes says how to give the classes.
#include <gtest/gtest.h>

#include "semloc/manifest.hpp"
#include "test_support.hpp"

using namespace semloc;
using semloc::test::TempDir;
using semloc::test::writeText;

namespace {
#define EXPECT_HAS(s, what) EXPECT_NE((s).find(what), std::string::npos) << (s)

void makeFolder(const TempDir& d, const std::string& sub, const std::string& csv) {
  test::fs::create_directories(d / sub);
  writeText(d / (sub + "/f1.pcd"), "x");
  writeText(d / (sub + "/f2.pcd"), "x");
  writeText(d / (sub + ".csv"), csv);
}
}  // namespace

TEST(ManifestTool, MergeKeepsTheNameUnlessNameIsGivenAndSaysSo) {
  TempDir d("mtool");
  makeFolder(d, "a", "f1,CR\nf2,HA\n");
  makeFolder(d, "b", "f1,CR\nf2,TO\n");
  const std::string tool = test::bin("semloc-manifest");
  auto r = test::run(tool + " --folder " + (d / "a") + " --csv " + (d / "a.csv") + " --sequence train --name first --out " +
                     (d / "m.json") + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_HAS(r.output, "--name = first\n");
  r = test::run(tool + " --folder " + (d / "b") + " --csv " + (d / "b.csv") + " --sequence test --merge " + (d / "m.json") +
                " --out " + (d / "m.json") + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_HAS(r.output, "--name = 'first' kept from --merge (no --name given)");
  EXPECT_EQ(loadManifest(d / "m.json").name, "first");
  r = test::run(tool + " --folder " + (d / "b") + " --csv " + (d / "b.csv") + " --sequence test2 --merge " + (d / "m.json") +
                " --name second --out " + (d / "m.json") + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_HAS(r.output, "--name = second (renames the --merge manifest)");
  const Manifest m = loadManifest(d / "m.json");
  EXPECT_EQ(m.name, "second");
  EXPECT_EQ(m.sequences.size(), 3u);
}

TEST(ManifestTool, UnknownLabelWithoutClassesGivesTheHint) {
  TempDir d("mtool");
  makeFolder(d, "a", "frame,label\nf1,corridor\nf2,CR\n");
  const auto r = test::run(test::bin("semloc-manifest") + " --folder " + (d / "a") + " --csv " + (d / "a.csv") +
                           " --out " + (d / "m.json") + " 2>&1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_HAS(r.output, "a.csv: line 2: label 'corridor' is not a known class code (without --classes");
  EXPECT_HAS(r.output, "give --classes FILE with \"code,name\" lines");
  writeText(d / "classes.csv", "code,name\ncorridor,Corridor\nCR,Other\n");
  const auto ok = test::run(test::bin("semloc-manifest") + " --folder " + (d / "a") + " --csv " + (d / "a.csv") +
                            " --classes " + (d / "classes.csv") + " --out " + (d / "m.json") + " 2>&1");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_EQ(loadManifest(d / "m.json").classes.code, (std::vector<std::string>{"corridor", "CR"}));
}
