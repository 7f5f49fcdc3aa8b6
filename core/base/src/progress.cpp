#include "semloc/progress.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>

namespace semloc {

namespace {
std::atomic<bool> g_quiet{false};
}

void Progress::setQuiet(bool q) { g_quiet = q; }
bool Progress::quiet() { return g_quiet; }

std::string formatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  const long t = std::lround(s);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t % 3600) / 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

std::string formatSeconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

Progress::Progress(std::string stage, std::uint64_t total, std::string unit)
    : stage_(std::move(stage)),
      unit_(std::move(unit)),
      total_(total),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_),
      tty_(::isatty(STDERR_FILENO) == 1) {}

double Progress::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::advance(std::uint64_t n) {
  done_ += n;
  if (g_quiet || stage_.empty() || total_ == 0) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  bool due = false;
  if (tty_) {
    due = since >= 0.25 || done_ == total_;
  } else {
    // every 10 % or every minute
    const int decile = static_cast<int>((10 * done_) / total_);
    if (decile >= next_decile_ && done_ < total_) {
      due = true;
      next_decile_ = decile + 1;
    }
    if (since >= 60) due = true;
  }
  if (due) {
    last_print_ = now;
    print();
  }
}

void Progress::print() {
  const double s = seconds();
  const double rate = s > 0 ? double(done_) / s : 0;
  char line[256];
  const double eta = rate > 0 ? double(total_ - done_) / rate : NAN;
  std::snprintf(line, sizeof line, "%s: %llu/%llu %s (%.0f %%), %.2f %s/s, ETA %s", stage_.c_str(),
                static_cast<unsigned long long>(done_), static_cast<unsigned long long>(total_), unit_.c_str(),
                100.0 * double(done_) / double(total_), rate, unit_.c_str(), formatDuration(eta).c_str());
  if (tty_) {
    std::fprintf(stderr, "\r%s\033[K", line);
    printed_inplace_ = true;
  } else {
    std::fprintf(stderr, "%s%s\n", printed_inplace_ ? "\r\033[K" : "", line);
    printed_inplace_ = false;
  }
  std::fflush(stderr);
}

void Progress::finish(const std::string& extra) {
  if (g_quiet || stage_.empty()) return;
  const double s = seconds();
  const double rate = s > 0 ? double(done_) / s : 0;
  char line[192];
  std::snprintf(line, sizeof line, "%s: done %llu %s in %.1f s (%.2f %s/s)", stage_.c_str(),
                static_cast<unsigned long long>(done_), unit_.c_str(), s, rate, unit_.c_str());
  std::fprintf(stderr, "%s%s%s%s\n", printed_inplace_ ? "\r\033[K" : "", line, extra.empty() ? "" : ", ",
               extra.c_str());
  printed_inplace_ = false;
  std::fflush(stderr);
}

}  // namespace semloc
