#include "semloc/files.hpp"

#include <signal.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "semloc/error.hpp"

namespace semloc {

namespace {

// The temporary files this process is writing, for the signal handler: a
// fixed table of heap strings that the handler only reads (unlink is
// async-signal-safe; malloc is not, so the handler never allocates).
constexpr std::size_t kSlots = 256;
std::array<std::atomic<char*>, kSlots> g_temps{};
std::mutex g_temps_mutex;  // writers only; the handler does not lock

void registerTemp(const std::string& tmp) {
  char* copy = strdup(tmp.c_str());
  std::lock_guard lock(g_temps_mutex);
  for (auto& slot : g_temps) {
    if (slot.load() == nullptr) {
      slot.store(copy);
      return;
    }
  }
  std::free(copy);  // more than kSlots at once: not removed on a signal, still never taken for fresh
}

extern "C" void removeTempsAndReraise(int sig) {
  for (auto& slot : g_temps) {
    char* p = slot.load();
    if (p != nullptr) unlink(p);
  }
  signal(sig, SIG_DFL);
  raise(sig);
}

/// "<path>.tmp-<pid>-<n>" files of processes that no longer run (a stage
/// killed by SIGKILL or a power cut): removed when the next writer of `path` starts.
void removeStaleTemps(const std::filesystem::path& p) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string prefix = p.filename().string() + ".tmp-";
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const auto dash = rest.find('-');
    if (dash == std::string::npos || dash == 0) continue;
    char* endp = nullptr;
    const long pid = std::strtol(rest.c_str(), &endp, 10);
    if (endp != rest.c_str() + dash || pid <= 0) continue;
    if (kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove(it->path(), ec);
  }
}

}  // namespace

void installTempCleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    // a file larger than `ulimit -f` fails its write (EFBIG) like a full disk,
    // reported by the writer, instead of killing the process
    signal(SIGXFSZ, SIG_IGN);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) {
      struct sigaction old {};
      sigaction(sig, nullptr, &old);
      if (old.sa_handler == SIG_IGN) continue;  // nohup & co. stay ignored
      struct sigaction sa {};
      sa.sa_handler = removeTempsAndReraise;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESETHAND;
      sigaction(sig, &sa, nullptr);
    }
  });
}

std::string tempPathFor(const std::string& path) {
  namespace fs = std::filesystem;
  static std::atomic<unsigned> counter{0};
  fs::path p(path);
  if (p.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
  }
  removeStaleTemps(p);
  std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  registerTemp(tmp);
  return tmp;
}

void releaseTemp(const std::string& tmp) {
  std::lock_guard lock(g_temps_mutex);
  for (auto& slot : g_temps) {
    char* p = slot.load();
    if (p != nullptr && tmp == p) {
      slot.store(nullptr);
      std::free(p);
      return;
    }
  }
}

void commitTemp(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    releaseTemp(tmp);
    fail(path, std::string("cannot rename temporary file into place (") + std::strerror(err) + ")");
  }
  releaseTemp(tmp);
}

void writeAtomically(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
  const std::string tmp = tempPathFor(path);
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    releaseTemp(tmp);
    throw;
  }
  commitTemp(tmp, path);
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  writeAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    out.close();  // flushes; a failed write or close leaves the stream failed
    if (!out) fail(path, "cannot write (disk full or not writable?)");
  });
}

}  // namespace semloc
