#pragma once
// The two clocks of the benchmark programs (pcl-baseline, bench-frame,
// bench-normals, bench-shot): this process's CPU seconds (user + sys, every
// thread) and a monotonic wall clock. Header-only and free of semloc code, so
// the plain-PCL baseline can use it too.
#include <sys/resource.h>

#include <chrono>

namespace bench {

/// User + system CPU seconds of this process so far.
inline double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// Monotonic wall-clock seconds.
inline double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace bench
