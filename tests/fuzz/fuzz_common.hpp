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
#include <filesystem>
#include <fstream>
#include <string>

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

}  // namespace semloc::fuzz
