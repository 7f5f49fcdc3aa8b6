#pragma once
// What every stage main shares: CLI11 parsing, --threads, echo of the resolved
// options, error reporting and the exit code. A stage main reads:
//
//   int main(int argc, char** argv) {
//     semloc::StageCli cli("detect", "Detect 3D keypoints in every frame of a sequence");
//     std::string manifest; cli.app().add_option("--manifest", manifest, "...")->required();
//     return cli.run(argc, argv, [&] { ...one call into core... ; cli.report("wrote ..."); });
//   }
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "semloc/params.hpp"

namespace semloc {

class StageCli {
 public:
  StageCli(std::string name, std::string description);
  CLI::App& app() { return app_; }
  /// Adds --threads N (0 = all cores) and returns a reference to the value.
  int& threadsOption();
  /// Adds a repeatable option (e.g. --param) of KEY=VALUE strings.
  std::vector<std::string>& paramOption(const std::string& flag, const std::string& help);
  /// Parse, echo every option ("stage: --opt = value"), apply --threads via
  /// tbb::global_control, silence PCL's per-point warnings, run body. Errors
  /// (semloc::Error, std::exception) print "stage: error: ..." and give 1;
  /// CLI errors give CLI11's code.
  int run(int argc, char** argv, const std::function<void()>& body);
  /// A result line: "stage: ...".
  void report(const std::string& line) const;
  const std::string& name() const { return name_; }
  /// The resolved options as JSON (for provenance), minus --threads.
  Json optionsJson() const;

 private:
  std::string name_;
  CLI::App app_;
  int threads_ = 0;
  std::vector<std::string> params_;
};

/// Run fn(i) for i in [0, n) with TBB; results must be written to slot i so the
/// output does not depend on scheduling. Exceptions propagate (first one wins
/// in index order is not guaranteed; the message names the frame's file).
void parallelFor(std::size_t n, const std::function<void(std::size_t)>& fn);

}  // namespace semloc
