// semloc::writeAtomically and writeFileAtomic: a file appears whole under its
// name or not at all, and no temporary is left beside it; readFile gives a
// file's bytes back.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "semloc/files.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using semloc::test::readText;
using semloc::test::TempDir;

/// The names in `dir`, sorted.
std::vector<std::string> namesIn(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Files, WriteAtomicallyRenamesTheWritersFileIntoPlace) {
  TempDir d("files");
  const std::string path = d / "sub/out.bin";
  std::string seen;
  semloc::writeAtomically(path, [&](const std::string& tmp) {
    seen = tmp;
    EXPECT_NE(tmp, path);
    EXPECT_EQ(fs::path(tmp).parent_path(), fs::path(path).parent_path());  // same folder: rename, not copy
    EXPECT_FALSE(fs::exists(path));
    std::ofstream(tmp, std::ios::binary) << "whole";
  });
  EXPECT_EQ(readText(path), "whole");
  EXPECT_FALSE(fs::exists(seen));
  EXPECT_EQ(namesIn(d.path() / "sub"), std::vector<std::string>{"out.bin"});
}

TEST(Files, WriteAtomicallyThatThrowsLeavesThePathAsItWasAndNoTemporary) {
  TempDir d("files");
  const std::string path = d / "out.txt";
  semloc::writeFileAtomic(path, "old");
  EXPECT_THROW(semloc::writeAtomically(path,
                                       [&](const std::string& tmp) {
                                         std::ofstream(tmp, std::ios::binary) << "half";
                                         throw std::runtime_error("interrupted");
                                       }),
               std::runtime_error);
  EXPECT_EQ(readText(path), "old");
  EXPECT_EQ(namesIn(d.path()), std::vector<std::string>{"out.txt"});

  const std::string fresh = d / "fresh.txt";
  EXPECT_THROW(semloc::writeAtomically(fresh, [](const std::string&) { throw std::runtime_error("no"); }),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(fresh));
}

TEST(Files, WriteFileAtomicReplacesAndFailsNamingThePath) {
  TempDir d("files");
  const std::string path = d / "a.txt";
  semloc::writeFileAtomic(path, "one");
  semloc::writeFileAtomic(path, std::string("two\0bytes", 9));
  EXPECT_EQ(readText(path), std::string("two\0bytes", 9));
  EXPECT_EQ(namesIn(d.path()), std::vector<std::string>{"a.txt"});
  // a folder where the file should go: the rename fails, the message names the path
  fs::create_directories(d.path() / "dir");
  const std::string msg = semloc::test::errorOf([&] { semloc::writeFileAtomic(d / "dir", "x"); });
  EXPECT_NE(msg.find(d / "dir"), std::string::npos) << msg;
  EXPECT_EQ(namesIn(d.path()), (std::vector<std::string>{"a.txt", "dir"}));
}

TEST(Files, ReadFileGivesTheBytesAndFailsNamingThePath) {
  TempDir d("files");
  const std::string path = d / "b.bin";
  const std::string bytes("\0one\r\ntwo\xff", 10);
  semloc::writeFileAtomic(path, bytes);
  EXPECT_EQ(semloc::readFile(path), bytes);
  EXPECT_EQ(semloc::readFile(path).size(), 10u);
  const std::string missing = d / "none.txt";
  const std::string msg = semloc::test::errorOf([&] { semloc::readFile(missing); });
  EXPECT_NE(msg.find(missing + ": cannot open"), std::string::npos) << msg;
}

}  // namespace
