#pragma once
// Shared by the fuzz targets (tests/fuzz/fuzz_*.cpp), built two ways:
// with clang -fsanitize=fuzzer,address,undefined by tools/fuzz (the entry
// point is LLVMFuzzerTestOneInput), and with the regular build inside
// tests/fuzz/replay_test.cpp, which defines SEMLOC_FUZZ_ENTRY to a name of
// its own per target and replays tests/fuzz/corpus/<target>/ through it.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "semloc/error.hpp"

#ifndef SEMLOC_FUZZ_ENTRY
#define SEMLOC_FUZZ_ENTRY LLVMFuzzerTestOneInput
#endif

namespace semloc::fuzz {

/// A scratch file for inputs a reader only takes by path: in /dev/shm (RAM)
/// when there is one; one per process and target, overwritten each input.
inline std::string scratchFile(const std::string& tag) {
  std::filesystem::path dir = std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm")
                                                                        : std::filesystem::temp_directory_path();
  return (dir / ("semloc-fuzz-" + std::to_string(::getpid()) + "-" + tag)).string();
}

inline void writeFile(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

/// Run a reader: semloc::Error is its normal rejection, and so is another
/// std::exception out of it (the image, TUM, SUN, spec and mat targets), unless
/// SEMLOC_FUZZ_STRICT=1 is set: then one is printed and aborts, to list them.
/// SEMLOC_FUZZ_VERBOSE=1 prints every rejection (to see how deep seeds go).
inline bool fuzzEnv(const char* name) {
  const char* s = std::getenv(name);
  return s && std::string(s) == "1";
}
template <class F>
void rejecting(F&& f) {
  static const bool strict = fuzzEnv("SEMLOC_FUZZ_STRICT"), verbose = fuzzEnv("SEMLOC_FUZZ_VERBOSE");
  try {
    f();
    if (verbose) std::fprintf(stderr, "semloc-fuzz: accepted\n");
  } catch (const semloc::Error& e) {
    if (verbose) std::fprintf(stderr, "semloc-fuzz: rejected: %s\n", e.what());
  } catch (const std::exception& e) {
    if (verbose) std::fprintf(stderr, "semloc-fuzz: rejected (std::exception): %s\n", e.what());
    if (strict) {
      std::fprintf(stderr, "semloc-fuzz: a std::exception that is not semloc::Error escaped: %s\n", e.what());
      std::abort();
    }
  }
}

}  // namespace semloc::fuzz
