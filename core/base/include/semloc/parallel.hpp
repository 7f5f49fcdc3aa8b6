#pragma once
// Parallel loops for the compute code (TBB behind a plain interface, so no
// caller includes TBB or the command-line layer). Calls nest: a loop over the
// points of one frame inside a loop over frames shares the one thread pool,
// so a single frame uses every core and many frames do not oversubscribe.
// Results must go to slot i: nothing may depend on the scheduling.
#include <cstddef>
#include <functional>

namespace semloc {

/// fn(i) for i in [0, n). `grain` = indices per task at least. The first
/// exception cancels the tasks not yet started and is rethrown.
void parallelFor(std::size_t n, const std::function<void(std::size_t)>& fn, std::size_t grain = 1);

/// fn(begin, end) over [0, n) cut into blocks of `block` indices (the last one
/// shorter). Blocks are fixed by n and block alone, never by the thread count,
/// so per-block partial results reduced in block order are deterministic.
void parallelBlocks(std::size_t n, std::size_t block, const std::function<void(std::size_t, std::size_t)>& fn);

/// Streams items 0..n-1 through three steps: load(i, slot) one at a time in
/// order (e.g. reading the input file, which HDF5 does not allow in parallel),
/// work(i, slot) in parallel, sink(i, slot) one at a time in order (e.g.
/// appending to the output). At most `in_flight` items are between load and
/// sink, and they are always consecutive, so the caller keeps item i's state
/// in slot i % in_flight of a buffer of in_flight entries: memory is bounded
/// by in_flight, never by n. An exception cancels the items not yet started
/// and is rethrown. Empty functions are skipped.
using StepFn = std::function<void(std::size_t item, std::size_t slot)>;
void orderedPipeline(std::size_t n, std::size_t in_flight, const StepFn& load, const StepFn& work,
                     const StepFn& sink);

/// Threads the current arena may use (the --threads limit, or the cores).
std::size_t maxConcurrency();

}  // namespace semloc
