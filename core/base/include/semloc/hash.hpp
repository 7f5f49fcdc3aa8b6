#pragma once
#include <cstddef>
#include <string>

#include "semloc/params.hpp"

namespace semloc {
/// XXH3-64 of a file's content as 16 hex digits; throws naming the file.
std::string hashFile(const std::string& path);
/// XXH3-64 of bytes in memory, as 16 hex digits.
std::string hashBytes(const void* data, std::size_t n);
/// {"path": path, "xxh3_64": hashFile(path)}
Json inputRecord(const std::string& path);
}  // namespace semloc
