#pragma once
// Progress of a long stage on stderr: frames done / total, frames per second
// and an ETA. On a terminal one line is rewritten in place (at most 4 times a
// second); otherwise (Make, a log file, a cluster job) a plain line is printed
// every 10 % or every minute, whichever comes first. Nothing at all when
// quiet. finish() prints the totals line, which is kept.
#include <chrono>
#include <cstdint>
#include <string>

namespace semloc {

class Progress {
 public:
  /// `stage`: the line's prefix ("describe"), empty = silent; `total`: frames to do.
  Progress(std::string stage, std::uint64_t total, std::string unit = "frames");
  /// `n` more frames are done (called in order, from one thread).
  void advance(std::uint64_t n = 1);
  /// The totals line: "<stage>: done N frames in S s (F frames/s)[, extra]".
  void finish(const std::string& extra = "");
  double seconds() const;

  /// Process-wide: no progress output (--quiet).
  static void setQuiet(bool quiet);
  static bool quiet();

 private:
  void print();
  std::string stage_, unit_;
  std::uint64_t total_, done_ = 0;
  std::chrono::steady_clock::time_point start_, last_print_;
  bool tty_;
  int next_decile_ = 1;
  bool printed_inplace_ = false;
};

/// "1h02m", "3m05s", "12s".
std::string formatDuration(double seconds);
/// "12.3 s".
std::string formatSeconds(double seconds);

}  // namespace semloc
