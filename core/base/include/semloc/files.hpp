#pragma once
// Files that appear whole or not at all: every output is written under a
// temporary name beside its target and renamed into place when complete, so
// a failed or interrupted stage never leaves a file Make would take for fresh.
#include <string>

namespace semloc {

/// "<path>.tmp-<pid>-<n>": unique within and across processes; creates the
/// parent folder. The caller renames it over `path` (commitTemp) or removes it.
std::string tempPathFor(const std::string& path);

/// rename(tmp, path), removing tmp and throwing semloc::Error naming `path` on failure.
void commitTemp(const std::string& tmp, const std::string& path);

/// Write text to `path` atomically (temporary name, then rename).
void writeFileAtomic(const std::string& path, const std::string& content);

}  // namespace semloc
