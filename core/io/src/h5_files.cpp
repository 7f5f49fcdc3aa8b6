// The files: an H5Writer writes a temporary file that commit() renames over
// its target, and a failed write (a full disk) is caught by semloc's HDF5
// error handler, which discards every file being written before the error
// unwinds; H5Reader opens an artifact, translating HDF5's failures into
// messages that name the file.
#include <hdf5.h>

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>

#include "h5_internal.hpp"
#include "semloc/error.hpp"
#include "semloc/h5io.hpp"

namespace semloc {

namespace h5detail {

namespace {

struct QuietHdf5 {
  QuietHdf5() { H5::Exception::dontPrint(); }
};
const QuietHdf5 quiet_hdf5;

}  // namespace

/// Point a file's descriptor at an anonymous in-memory file, so that what
/// HDF5 still writes to a file being discarded (after a failed write: a full
/// disk) goes nowhere and cannot fail. A close that fails leaves HDF5's file
/// table in a state its exit handler crashes on (a segfault after the error
/// message), and a failed write is retried by every later flush and close.
void discardWrites(hid_t fid) {
  void* handle = nullptr;
  if (H5Fget_vfd_handle(fid, H5P_DEFAULT, &handle) < 0 || handle == nullptr) return;
  const int fd = *static_cast<int*>(handle);
  const int mem = memfd_create("semloc-discarded", 0);
  if (mem < 0) return;
  dup2(mem, fd);
  ::close(mem);
}

namespace {

// The files being written: on the first failed write (HDF5's error stack
// holds a write error) every one of them is discarded at once, before the
// error unwinds through dataset destructors whose closes would write again.
std::mutex g_writers_mutex;
std::vector<hid_t> g_writers;
std::atomic<bool> g_write_failed{false};

herr_t onHdf5Error(hid_t stack, void*) {
  bool write_failed = false;
  H5Ewalk2(
      stack, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        if (e->min_num == H5E_WRITEERROR || e->min_num == H5E_CANTFLUSH || e->min_num == H5E_OVERFLOW)
          *static_cast<bool*>(data) = true;
        return 0;
      },
      &write_failed);
  if (write_failed) {
    g_write_failed = true;
    std::lock_guard lock(g_writers_mutex);
    for (hid_t fid : g_writers) discardWrites(fid);
    g_writers.clear();
  }
  return 0;  // and nothing printed: semloc's own message names the file
}

}  // namespace

// The thread-safe HDF5 keeps one error stack per thread, each printing by
// default: every thread that calls HDF5 installs semloc's handler first.
void quietHdf5Thread() {
  thread_local bool quiet = false;
  if (!quiet) {
    H5Eset_auto2(H5E_DEFAULT, onHdf5Error, nullptr);
    quiet = true;
  }
}

void addWriter(hid_t fid) {
  std::lock_guard lock(g_writers_mutex);
  g_writers.push_back(fid);
}

/// False when the file was already discarded after a failed write.
bool removeWriter(hid_t fid) {
  std::lock_guard lock(g_writers_mutex);
  auto it = std::find(g_writers.begin(), g_writers.end(), fid);
  if (it == g_writers.end()) return false;
  g_writers.erase(it);
  return true;
}

}  // namespace h5detail

using namespace h5detail;

H5Writer::H5Writer(std::string path) : path_(std::move(path)) {
  quietHdf5Thread();
  tmp_ = tempPathFor(path_);
  hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_obj_track_times(fcpl, false);
  H5Pset_attr_phase_change(fcpl, kMaxCompactAttributes, 0);
  // The HDF5 1.10 file format, pinned: every metadata structure (superblock,
  // object headers, chunk indexes) carries a checksum, so a damaged byte
  // anywhere is an error on read, and the bytes do not depend on the library's
  // version. Readable by HDF5 >= 1.10 (h5py, HDFView 3).
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110);
  fid_ = H5Fcreate(tmp_.c_str(), H5F_ACC_TRUNC, fcpl, fapl);
  H5Pclose(fapl);
  H5Pclose(fcpl);
  if (fid_ < 0) {
    std::remove(tmp_.c_str());
    releaseTemp(tmp_);
    semloc::fail(path_, "cannot create (folder not writable or disk full?)");
  }
  addWriter(fid_);
  hid_t gid = H5Gopen2(fid_, "/", H5P_DEFAULT);
  if (gid < 0) {
    removeWriter(fid_);
    discardWrites(fid_);
    H5Fclose(fid_);
    fid_ = -1;
    std::remove(tmp_.c_str());
    releaseTemp(tmp_);
    semloc::fail(path_, "cannot open the root group of a new file");
  }
  H5::Group g(gid);
  H5Gclose(gid);  // H5::Group(id) took its own reference
  root_ = std::make_unique<H5Group>(g, path_, "/");
}

H5Writer::~H5Writer() {
  if (committed_) return;
  quietHdf5Thread();
  root_.reset();
  std::remove(tmp_.c_str());
  if (fid_ >= 0) {
    if (removeWriter(fid_)) discardWrites(fid_);  // discarded: its close must not touch the disk
    H5Fclose(fid_);
  }
  fid_ = -1;
  releaseTemp(tmp_);
}

void H5Writer::commit() {
  quietHdf5Thread();
  root_.reset();
  bool flushed = H5Fflush(fid_, H5F_SCOPE_GLOBAL) >= 0;
  // a write that failed earlier, caught and ignored somewhere, discarded the file
  if (!removeWriter(fid_)) flushed = false;
  if (!flushed) discardWrites(fid_);
  const bool closed = H5Fclose(fid_) >= 0;
  fid_ = -1;  // never closed twice, even when closing failed
  if (!flushed || !closed) {
    std::remove(tmp_.c_str());
    releaseTemp(tmp_);
    semloc::fail(path_, "cannot finish writing (disk full?)");
  }
  commitTemp(tmp_, path_);
  committed_ = true;
}

H5Reader::H5Reader(std::string path) : path_(std::move(path)) {
  quietHdf5Thread();
  if (!std::filesystem::exists(path_)) semloc::fail(path_, "no such file");
  if (H5Fis_hdf5(path_.c_str()) <= 0) semloc::fail(path_, "not an HDF5 file (or its first bytes are damaged)");
  try {
    // frame-range reads touch each chunk once; an 8 MiB chunk cache keeps the
    // chunk shared by two consecutive ranges decoded once
    H5::FileAccPropList fapl;
    fapl.setCache(0, 521, 8 * 1024 * 1024, 0.75);
    file_ = std::make_unique<H5::H5File>(path_, H5F_ACC_RDONLY, H5::FileCreatPropList::DEFAULT, fapl);
    root_ = std::make_unique<H5Group>(file_->openGroup("/"), path_, "/");
  } catch (const H5::Exception& e) {
    std::error_code ec;
    semloc::fail(path_, "truncated or damaged HDF5 file (" + std::to_string(std::filesystem::file_size(path_, ec)) +
                            " bytes): HDF5 cannot open it; remove it and rerun the stage that wrote it");
  }
}

bool hdf5WriteFailed() { return g_write_failed.load(); }

}  // namespace semloc
