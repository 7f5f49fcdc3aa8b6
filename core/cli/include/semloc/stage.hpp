#pragma once
// What every stage main shares: CLI11 parsing, --threads, echo of the resolved
// options, error reporting and the exit code. A stage main reads:
//
//   int main(int argc, char** argv) {
//     semloc::StageCli cli("detect", "Detect 3D keypoints in every frame of a sequence");
//     semloc::DetectStageOptions o;         // semloc/stage_options.hpp
//     semloc::bindOptions(cli, o);       // semloc/options.hpp
//     return cli.run(argc, argv, [&] { ...one call into core... ; cli.report("wrote ..."); });
//   }
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "semloc/params.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/progress.hpp"
#include "semloc/smooth.hpp"

namespace semloc {

class StageCli {
 public:
  StageCli(std::string name, std::string description);
  CLI::App& app() { return app_; }
  /// Adds --threads N (0 = all cores) and returns a reference to the value.
  int& threadsOption();
  /// Adds --threads, --in-flight N and --quiet for a streaming stage; the
  /// returned options carry the stage name as progress prefix (empty with --quiet).
  StreamOptions& streamOptions();
  /// Adds --frames A:B and --shard i/n (at most one) to a streaming stage that
  /// can compute part of a sequence (detect, describe, encode): they set
  /// streamOptions().frames (FrameSelection).
  void shardOptions();
  /// Validator for integer options: plain decimals only (CLI11 would read
  /// "050" as octal 40 and "0x10" as 16).
  static const CLI::Validator& decimal();
  /// Decimal integers >= 1 and >= 0; messages never print a 300-digit bound.
  static const CLI::Validator& positive();
  static const CLI::Validator& nonNegative();
  /// Real numbers: finite and >= 0.
  static const CLI::Validator& finiteNonNegative();

  /// Exit status of every stage: 0 done, 1 error (a file or its content; the
  /// message names it), 2 usage error (options), 3 gap (the data cannot
  /// support the computation, e.g. fewer descriptors than K: `<out>.gap`
  /// holds the cause), 128+N killed by signal N (no temporary file left).
  static constexpr int kExitError = 1, kExitUsage = 2, kExitGap = 3;
  /// A rule across options (an options struct's check(), see semloc/options.hpp):
  /// run() calls it right after parsing; a semloc::Error it throws is a usage
  /// error (exit 2), before any file is read.
  void addCheck(std::function<void()> check) { checks_.push_back(std::move(check)); }
  /// Parse, echo every option ("stage: --opt = value"), apply --threads via
  /// tbb::global_control, silence PCL's per-point warnings, run body. Errors
  /// (semloc::Error, std::exception) print "stage: error: ..." and give 1;
  /// CLI errors give CLI11's code.
  int run(int argc, char** argv, const std::function<void()>& body);
  /// A result line: "stage: ...".
  void report(const std::string& line) const;
  const std::string& name() const { return name_; }
  /// The resolved options as JSON (for provenance), minus those that never
  /// change an output (--threads, --in-flight, --quiet).
  Json optionsJson() const;

 private:
  std::string outPath() const;  // --out (or --out-dir) as given, "" if none
  std::string gapPath() const;  // "<out>.gap"
  void checkOutputsAreNotInputs() const;
  void removeGap() const;
  void writeGap(const std::string& cause) const;
  std::string name_;
  CLI::App app_;
  int threads_ = 0;
  bool quiet_ = false;
  StreamOptions stream_;
  std::vector<std::function<void()>> checks_;
};

/// The smoothing candidates of smooth and localize (an options struct's
/// SmoothGrid field, semloc/options.hpp): --emission, --transition, --prior, --floor, --window into `grid`, which
/// must outlive the parse.
void bindSmoothGrid(CLI::App& app, SmoothGrid& grid);

}  // namespace semloc
