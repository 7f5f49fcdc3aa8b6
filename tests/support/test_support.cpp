#include "test_support.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>

namespace semloc::test {

TempDir::TempDir(const std::string& tag) {
  static std::atomic<int> counter{0};
  auto base = fs::temp_directory_path();
  path_ = base / (tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  fs::remove_all(path_);
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  if (!std::getenv("SEMLOC_KEEP_TMP")) {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
}

RunResult run(const std::string& command) {
  RunResult r;
  std::string cmd = command + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("popen failed: " + command);
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::string bin(const std::string& name) { return std::string(SEMLOC_BIN_DIR) + "/" + name; }
std::string sourceDir() { return SEMLOC_SOURCE_DIR; }
std::string kinectDir() { return SEMLOC_KINECT_DIR; }

std::vector<std::string> kinectFrames() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(kinectDir(), ec))
    if (e.path().extension() == ".pcd") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  // The frames ship with the repository (tests/data/kinect): a missing one is a
  // broken checkout, not a reason to skip.
  if (out.size() != 7) throw std::runtime_error("expected the 7 Kinect frames in " + kinectDir() + ", found " +
                                                std::to_string(out.size()));
  return out;
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

bool sameBytes(const std::string& a, const std::string& b) { return readText(a) == readText(b); }

std::string xmlProblem(const std::string& s) {
  std::vector<std::string> stack;
  std::size_t i = 0;
  while (i < s.size()) {
    if (s[i] == '&') {
      const auto semi = s.find(';', i);
      if (semi == std::string::npos || semi - i > 6) return "bare & at " + std::to_string(i);
      i = semi + 1;
      continue;
    }
    if (s[i] != '<') { ++i; continue; }
    const auto close = s.find('>', i);
    if (close == std::string::npos) return "unterminated tag";
    std::string tag = s.substr(i + 1, close - i - 1);
    if (tag.find('<') != std::string::npos) return "'<' inside a tag at " + std::to_string(i);
    i = close + 1;
    if (tag.empty()) return "empty tag";
    if (tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (stack.empty() || stack.back() != name) return "unbalanced </" + name + ">";
      stack.pop_back();
      continue;
    }
    if (tag.back() == '/') continue;
    stack.push_back(tag.substr(0, tag.find_first_of(" \t\n")));
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  return "";
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return "";
}

std::size_t countOf(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

std::string makePipeline(const TempDir& d, const std::string& demo_opts, const std::string& args) {
  return "cd " + d.path().string() + " && make -f " + sourceDir() + "/Makefile.pipeline BUILD=" +
         fs::path(SEMLOC_BIN_DIR).parent_path().string() + " SEMLOC_BUILD=0 WORK=work DEMO_OPTS='" + demo_opts +
         "' " + args;
}

std::vector<std::string> stagesPlanned(const std::string& out) {
  std::vector<std::string> stages;
  static const std::regex re("/bin/([a-z-]+) ");
  for (std::sregex_iterator it(out.begin(), out.end(), re), end; it != end; ++it) stages.push_back((*it)[1]);
  return stages;
}

std::vector<std::string> treeDifferences(const fs::path& a, const fs::path& b) {
  auto files = [](const fs::path& root) {
    std::set<std::string> f;
    for (const auto& e : fs::recursive_directory_iterator(root))
      if (e.is_regular_file() && e.path().filename() != "manifest.path" && e.path().filename() != ".semloc.lock")
        f.insert(fs::relative(e.path(), root).string());
    return f;
  };
  const auto fa = files(a), fb = files(b);
  std::vector<std::string> d;
  for (const auto& f : fa)
    if (!fb.count(f)) d.push_back("only in " + a.string() + ": " + f);
    else if (!sameBytes((a / f).string(), (b / f).string())) d.push_back("differs: " + f);
  for (const auto& f : fb)
    if (!fa.count(f)) d.push_back("only in " + b.string() + ": " + f);
  return d;
}

}  // namespace semloc::test
