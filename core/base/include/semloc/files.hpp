#pragma once
// Files that appear whole or not at all: every output is written under a
// temporary name beside its target and renamed into place when complete, so
// a failed or interrupted stage never leaves a file Make would take for fresh.
#include <functional>
#include <string>

namespace semloc {

/// "<path>.tmp-<pid>-<n>": unique within and across processes; creates the
/// parent folder and removes the temporaries of `path` left by processes that
/// no longer run (killed with SIGKILL). The caller renames it over `path`
/// (commitTemp) or removes it and calls releaseTemp. Until then the signal
/// handlers of installTempCleanup remove it.
std::string tempPathFor(const std::string& path);

/// Forget a temporary file that was removed (commitTemp does it itself).
void releaseTemp(const std::string& tmp);

/// SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE: remove this process's
/// temporary files, then die of the signal as before (exit status 128+sig).
/// SIGXFSZ is ignored, so a file over `ulimit -f` is a failed write (EFBIG)
/// reported like a full disk. Called once by every stage at start.
void installTempCleanup();

/// rename(tmp, path), removing tmp and throwing semloc::Error naming `path` on failure.
void commitTemp(const std::string& tmp, const std::string& path);

/// The whole file, as bytes. Throws semloc::Error "<path>: cannot open" when it
/// cannot be opened.
std::string readFile(const std::string& path);

/// Write text to `path` atomically (temporary name, then rename).
void writeFileAtomic(const std::string& path, const std::string& content);

/// Write `path` atomically with a writer that takes a file name (PCL's
/// savePCDFile*, libpng, stb_image_write, libmatio): `write` creates the file
/// at the temporary name it is given, which is then renamed over `path`. If
/// `write` throws, the temporary is removed, `path` is left as it was and the
/// exception passes on; `write` reports its library's failure by throwing.
void writeAtomically(const std::string& path, const std::function<void(const std::string& tmp)>& write);

}  // namespace semloc
