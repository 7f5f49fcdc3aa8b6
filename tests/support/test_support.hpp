#pragma once
// Helpers shared by the tests: temp folders, running the real executables,
// the real Kinect frames.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace semloc::test {

namespace fs = std::filesystem;

/// A fresh folder under the system temp dir, removed at destruction
/// (kept when SEMLOC_KEEP_TMP is set, for debugging).
class TempDir {
 public:
  explicit TempDir(const std::string& tag = "semloc");
  ~TempDir();
  const fs::path& path() const { return path_; }
  std::string operator/(const std::string& rel) const { return (path_ / rel).string(); }

 private:
  fs::path path_;
};

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

/// Run a shell command line, capturing its output.
RunResult run(const std::string& command);
/// Path of a built executable (stage or tool), e.g. bin("detect").
std::string bin(const std::string& name);
std::string sourceDir();
/// The real Kinect frames in tests/data/kinect (sorted).
std::vector<std::string> kinectFrames();
std::string kinectDir();
std::string readText(const std::string& path);
void writeText(const std::string& path, const std::string& text);
bool sameBytes(const std::string& a, const std::string& b);
/// Tag balance of an XML/SVG text: "" when every opened element is closed in
/// order with no stray '<' or '&', else what is wrong.
std::string xmlProblem(const std::string& s);
/// `cd DIR && make -f <repo>/Makefile.pipeline` with the built executables
/// (SEMLOC_BUILD=0), WORK=work, the given demo building (synth options) and ARGS.
std::string makePipeline(const TempDir& d, const std::string& demo_opts, const std::string& args);
/// The stage executables a `make -n` printed, in order.
std::vector<std::string> stagesPlanned(const std::string& make_dry_run_output);
/// The files of two WORK folders that differ: present in one only, or with
/// other bytes ("only in a: x", "differs: x"), sorted; empty when the trees
/// are the same. manifest.path (an absolute path) and the lock are skipped.
std::vector<std::string> treeDifferences(const fs::path& a, const fs::path& b);
/// Occurrences of `what` in `s`.
std::size_t countOf(const std::string& s, const std::string& what);
/// The message of the exception f throws; "" and a test failure if it throws none.
std::string errorOf(const std::function<void()>& f);

}  // namespace semloc::test
