#pragma once
// semloc's one exception type: every message names the file (or option) at fault.
#include <stdexcept>
#include <string>

namespace semloc {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The data cannot support the computation (a result, not a fault): fewer
/// descriptors than K, a training sequence with one class... A stage exits
/// with code 3 and writes the cause to "<out>.gap" for the grid's table.
class DataGap : public Error {
 public:
  DataGap(const std::string& file, std::string cause) : Error(file + ": " + cause), cause_(std::move(cause)) {}
  const std::string& cause() const { return cause_; }

 private:
  std::string cause_;
};

/// Error about a file: "<path>: <what>".
[[noreturn]] inline void fail(const std::string& path, const std::string& what) {
  throw Error(path + ": " + what);
}

}  // namespace semloc
