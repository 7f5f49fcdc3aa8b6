#pragma once
// semloc's one exception type: every message names the file (or option) at fault.
#include <stdexcept>
#include <string>

namespace semloc {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Error about a file: "<path>: <what>".
[[noreturn]] inline void fail(const std::string& path, const std::string& what) {
  throw Error(path + ": " + what);
}

}  // namespace semloc
