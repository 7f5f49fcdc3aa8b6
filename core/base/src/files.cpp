#include "semloc/files.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "semloc/error.hpp"

namespace semloc {

std::string tempPathFor(const std::string& path) {
  namespace fs = std::filesystem;
  static std::atomic<unsigned> counter{0};
  fs::path p(path);
  if (p.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
  }
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

void commitTemp(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    fail(path, "cannot rename temporary file into place");
  }
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  const std::string tmp = tempPathFor(path);
  {
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      fail(path, "cannot write (disk full or not writable?)");
    }
  }
  commitTemp(tmp, path);
}

}  // namespace semloc
