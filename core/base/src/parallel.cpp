#include "semloc/parallel.hpp"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>

namespace semloc {

void parallelFor(std::size_t n, const std::function<void(std::size_t)>& fn, std::size_t grain) {
  if (n == 0) return;
  if (n == 1) return fn(0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain == 0 ? 1 : grain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) fn(i);
                    });
}

void parallelBlocks(std::size_t n, std::size_t block, const std::function<void(std::size_t, std::size_t)>& fn) {
  if (n == 0) return;
  if (block == 0) block = n;
  const std::size_t nb = (n + block - 1) / block;
  parallelFor(nb, [&](std::size_t b) { fn(b * block, std::min(n, (b + 1) * block)); });
}

void orderedPipeline(std::size_t n, std::size_t in_flight, const StepFn& load, const StepFn& work,
                     const StepFn& sink) {
  if (n == 0) return;
  if (in_flight == 0) in_flight = 1;
  std::size_t next = 0;
  tbb::parallel_pipeline(
      in_flight,
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& fc) -> std::size_t {
                                            if (next == n) {
                                              fc.stop();
                                              return 0;
                                            }
                                            const std::size_t i = next++;
                                            if (load) load(i, i % in_flight);
                                            return i;
                                          }) &
          tbb::make_filter<std::size_t, std::size_t>(tbb::filter_mode::parallel,
                                                     [&](std::size_t i) {
                                                       if (work) work(i, i % in_flight);
                                                       return i;
                                                     }) &
          tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order, [&](std::size_t i) {
            if (sink) sink(i, i % in_flight);
          }));
}

std::size_t maxConcurrency() {
  int c = tbb::this_task_arena::max_concurrency();
  const auto limit = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  std::size_t n = c > 0 ? static_cast<std::size_t>(c) : 1;
  return limit > 0 ? std::min(n, static_cast<std::size_t>(limit)) : n;
}

}  // namespace semloc
