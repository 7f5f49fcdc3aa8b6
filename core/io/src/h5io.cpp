#include "semloc/h5io.hpp"

#include <hdf5.h>
#include <zlib.h>

#include <sys/mman.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <bit>
#include <cstring>
#include <atomic>
#include <mutex>
#include <numeric>

#include "semloc/error.hpp"
#include "semloc/hash.hpp"
#include "semloc/parallel.hpp"

namespace semloc {

constexpr std::size_t kChunkBytes = 512 * 1024;  // uncompressed bytes per chunk (target)
constexpr int kDeflateLevel = 4;
// Attributes stay in their object header (checksummed), never in the
// "dense" fractal-heap storage HDF5 switches to beyond 8 by default.
constexpr unsigned kMaxCompactAttributes = 1000;

namespace {

struct QuietHdf5 {
  QuietHdf5() { H5::Exception::dontPrint(); }
};
const QuietHdf5 quiet_hdf5;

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

template <class T> const H5::PredType& memType();
template <> const H5::PredType& memType<float>() { return H5::PredType::NATIVE_FLOAT; }
template <> const H5::PredType& memType<double>() { return H5::PredType::NATIVE_DOUBLE; }
template <> const H5::PredType& memType<std::int32_t>() { return H5::PredType::NATIVE_INT32; }
template <> const H5::PredType& memType<std::int64_t>() { return H5::PredType::NATIVE_INT64; }
template <> const H5::PredType& memType<std::uint32_t>() { return H5::PredType::NATIVE_UINT32; }
template <> const H5::PredType& memType<std::uint64_t>() { return H5::PredType::NATIVE_UINT64; }
// file types: little-endian IEEE / two's complement, independent of the writer
template <class T> const H5::PredType& fileType();
template <> const H5::PredType& fileType<float>() { return H5::PredType::IEEE_F32LE; }
template <> const H5::PredType& fileType<double>() { return H5::PredType::IEEE_F64LE; }
template <> const H5::PredType& fileType<std::int32_t>() { return H5::PredType::STD_I32LE; }
template <> const H5::PredType& fileType<std::int64_t>() { return H5::PredType::STD_I64LE; }
template <> const H5::PredType& fileType<std::uint32_t>() { return H5::PredType::STD_U32LE; }
template <> const H5::PredType& fileType<std::uint64_t>() { return H5::PredType::STD_U64LE; }

// Strings are fixed-length (variable-length ones live in HDF5's global heap,
// the one structure of the file format without a checksum), in chunks that
// Fletcher32 covers; each string dataset also carries the XXH3 of its strings
// (each prefixed by its length) as the fixed-length attribute "xxh3", checked
// on read.
std::string stringsDigest(const std::vector<std::string>& v) {
  std::string all;
  for (const auto& s : v) {
    const std::uint64_t n = s.size();
    all.append(reinterpret_cast<const char*>(&n), sizeof n);
    all += s;
  }
  return hashBytes(all.data(), all.size());
}

H5::StrType fixedString(std::size_t n);

void writeDigest(H5::DataSet& ds, const std::vector<std::string>& v) {
  const std::string d = stringsDigest(v);
  const H5::StrType t = fixedString(d.size());
  H5::Attribute a = ds.createAttribute("xxh3", t, H5::DataSpace(H5S_SCALAR));
  a.write(t, d.data());
}

/// True when the digest matches. A missing digest, or one that is not a
/// fixed-length string of the digest's size, does not match: reading a
/// variable-length one would go through the unchecked global heap (a damaged
/// heap crashed HDF5 there, found by the bit-flip fault test).
bool digestMatches(const H5::DataSet& ds, const std::vector<std::string>& v) {
  if (!ds.attrExists("xxh3")) return false;
  H5::Attribute a = ds.openAttribute("xxh3");
  const H5::StrType t = a.getStrType();
  const std::string want = stringsDigest(v);
  if (t.isVariableStr() || t.getSize() != want.size() || a.getSpace().getSimpleExtentNpoints() != 1) return false;
  std::string d(want.size(), '\0');
  a.read(t, d.data());
  return d == want;
}

constexpr const char* kStringsDamaged = "damaged data (checksum mismatch of its strings)";
constexpr const char* kOldStrings =
    "variable-length strings: written by a semloc before schema 3 (or damaged); rerun the stage that wrote it";

/// A fixed-length UTF-8 string type of n bytes (at least 1), NUL-padded.
H5::StrType fixedString(std::size_t n) {
  H5::StrType t(H5::PredType::C_S1, std::max<std::size_t>(1, n));
  t.setCset(H5T_CSET_UTF8);
  t.setStrpad(H5T_STR_NULLPAD);
  return t;
}

/// The strings of a fixed-length string buffer: each up to its first NUL.
std::vector<std::string> splitFixed(const std::vector<char>& buf, std::size_t size, std::size_t n) {
  std::vector<std::string> v;
  v.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const char* b = buf.data() + i * size;
    v.emplace_back(b, strnlen(b, size));
  }
  return v;
}

/// Dataset creation properties: no timestamps, so equal content = equal bytes.
H5::DSetCreatPropList datasetProps() {
  H5::DSetCreatPropList p;
  H5Pset_obj_track_times(p.getId(), false);
  return p;
}

/// The message of a failed read: almost always a chunk whose Fletcher32
/// checksum does not match (damaged bytes) or a truncated file.
std::string damaged(const H5::Exception& e) {
  return "cannot read dataset: damaged data (checksum mismatch or truncated file; " + e.getDetailMsg() + ")";
}

}  // namespace

std::string H5Group::child(const std::string& name) const {
  return (path_ == "/" ? "/" : path_ + "/") + name;
}

void H5Group::fail(const std::string& name, const std::string& what) const {
  semloc::fail(file_, (name.empty() ? path_ : child(name)) + ": " + what);
}

H5Group H5Group::group(const std::string& name) {
  hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, false);
  H5Pset_attr_phase_change(gcpl, kMaxCompactAttributes, 0);
  hid_t id = H5Gcreate2(g_.getId(), name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  if (id < 0) fail(name, "cannot create group");
  H5::Group g(id);
  H5Gclose(id);  // H5::Group(id) took its own reference
  return H5Group(g, file_, child(name));
}

H5Group H5Group::openGroup(const std::string& name) const {
  if (!has(name)) fail(name, "missing group");
  try {
    return H5Group(g_.openGroup(name), file_, child(name));
  } catch (const H5::Exception&) {
    fail(name, "not a group");
  }
}

bool H5Group::has(const std::string& name) const {
  return H5Lexists(g_.getId(), name.c_str(), H5P_DEFAULT) > 0;
}

namespace {

template <class T> H5Elem elemOf();
template <> H5Elem elemOf<float>() { return H5Elem::F32; }
template <> H5Elem elemOf<double>() { return H5Elem::F64; }
template <> H5Elem elemOf<std::int32_t>() { return H5Elem::I32; }
template <> H5Elem elemOf<std::int64_t>() { return H5Elem::I64; }
template <> H5Elem elemOf<std::uint32_t>() { return H5Elem::U32; }
template <> H5Elem elemOf<std::uint64_t>() { return H5Elem::U64; }

template <class T>
void writeVec(H5Group& self, const std::string& name, const std::vector<T>& v, std::vector<hsize_t> dims) {
  if (dims.empty()) dims = {static_cast<hsize_t>(v.size())};
  hsize_t n = std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>());
  if (n != v.size()) self.fail(name, "internal: shape does not match data size");
  H5RowWriter w(self, name, elemOf<T>(), std::vector<hsize_t>(dims.begin() + 1, dims.end()), dims[0]);
  if (dims[0] > 0) w.append(v.data(), dims[0]);
  w.finish();
}

template <class T>
void readVec(const H5::Group& g, const H5Group& self, const std::string& name, std::vector<T>& v,
             std::vector<hsize_t>* dims_out) {
  quietHdf5Thread();
  if (!self.has(name)) self.fail(name, "missing dataset");
  try {
    H5::DataSet ds = g.openDataSet(name);
    H5::DataSpace sp = ds.getSpace();
    int rank = sp.getSimpleExtentNdims();
    std::vector<hsize_t> dims(rank);
    sp.getSimpleExtentDims(dims.data());
    H5T_class_t cls = ds.getTypeClass();
    bool want_float = std::is_floating_point_v<T>;
    if ((cls == H5T_FLOAT) != want_float || (cls != H5T_FLOAT && cls != H5T_INTEGER))
      self.fail(name, "unexpected element type");
    hsize_t n = std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>());
    v.resize(n);
    if (n > 0) ds.read(v.data(), memType<T>());
    if (dims_out) *dims_out = dims;
  } catch (const H5::Exception& e) {
    self.fail(name, damaged(e));
  }
}

}  // namespace

#define SEMLOC_H5_VEC(T)                                                                        \
  void H5Group::write(const std::string& name, const std::vector<T>& v, std::vector<hsize_t> d) { \
    writeVec(*this, name, v, std::move(d));                                                      \
  }                                                                                              \
  void H5Group::read(const std::string& name, std::vector<T>& v, std::vector<hsize_t>* d) const { \
    readVec(g_, *this, name, v, d);                                                              \
  }
SEMLOC_H5_VEC(float)
SEMLOC_H5_VEC(double)
SEMLOC_H5_VEC(std::int32_t)
SEMLOC_H5_VEC(std::int64_t)
SEMLOC_H5_VEC(std::uint32_t)
SEMLOC_H5_VEC(std::uint64_t)
#undef SEMLOC_H5_VEC

void H5Group::write(const std::string& name, const std::vector<std::string>& v) {
  quietHdf5Thread();
  std::size_t width = 1;
  for (const auto& x : v) width = std::max(width, x.size());
  std::vector<char> buf(v.size() * width, '\0');
  for (std::size_t i = 0; i < v.size(); ++i) std::memcpy(buf.data() + i * width, v[i].data(), v[i].size());
  try {
    // fixed-length strings in checksummed chunks (Fletcher32), plus an XXH3
    // digest attribute: nothing of them lives in the unchecked global heap
    auto t = fixedString(width);
    H5::DSetCreatPropList p = datasetProps();
    const hsize_t dims[1] = {v.size()}, maxdims[1] = {H5S_UNLIMITED};
    const hsize_t chunk[1] = {std::max<hsize_t>(1, chunkRows(width, v.size()))};
    p.setChunk(1, chunk);
    p.setDeflate(kDeflateLevel);
    p.setFletcher32();
    H5::DataSet ds = g_.createDataSet(name, t, H5::DataSpace(1, dims, maxdims), p);
    if (!v.empty()) ds.write(buf.data(), t);
    writeDigest(ds, v);
  } catch (const H5::Exception& e) {
    fail(name, "cannot write strings (disk full? " + e.getDetailMsg() + ")");
  }
}

void H5Group::writeString(const std::string& name, const std::string& s) { write(name, std::vector<std::string>{s}); }

void H5Group::read(const std::string& name, std::vector<std::string>& v) const {
  if (!has(name)) fail(name, "missing dataset");
  try {
    H5::DataSet ds = g_.openDataSet(name);
    if (ds.getTypeClass() != H5T_STRING) fail(name, "expected strings");
    H5::DataSpace sp = ds.getSpace();
    if (sp.getSimpleExtentNdims() != 1) fail(name, "expected a 1-D string array");
    hsize_t n = 0;
    sp.getSimpleExtentDims(&n);
    if (ds.getStrType().isVariableStr()) fail(name, kOldStrings);
    const std::size_t width = ds.getStrType().getSize();
    if (width == 0 || (n > 0 && width > (std::size_t{1} << 40) / n)) fail(name, "damaged string type");
    std::vector<char> buf(n * width);
    auto t = fixedString(width);
    if (n > 0) ds.read(buf.data(), t);
    v = splitFixed(buf, width, n);
    if (!digestMatches(ds, v)) fail(name, kStringsDamaged);
  } catch (const H5::Exception& e) {
    fail(name, "cannot read strings (" + e.getDetailMsg() + ")");
  }
}

std::string H5Group::readString(const std::string& name) const {
  // a one-string array: read() refuses variable-length strings (and so any
  // scalar one of older files) before HDF5 reads its unchecked global heap
  std::vector<std::string> v;
  read(name, v);
  if (v.size() != 1) fail(name, "expected one string");
  return v[0];
}

std::vector<hsize_t> H5Group::dims(const std::string& name) const {
  if (!has(name)) fail(name, "missing dataset");
  try {
    H5::DataSpace sp = g_.openDataSet(name).getSpace();
    std::vector<hsize_t> d(sp.getSimpleExtentNdims());
    sp.getSimpleExtentDims(d.data());
    return d;
  } catch (const H5::Exception& e) {
    fail(name, "damaged metadata (" + e.getDetailMsg() + ")");
  }
}

namespace {

template <class T>
void readRowsImpl(const H5::Group& g, const H5Group& self, const std::string& name, hsize_t begin, hsize_t end,
                  std::vector<T>& v) {
  quietHdf5Thread();
  if (!self.has(name)) self.fail(name, "missing dataset");
  try {
    H5::DataSet ds = g.openDataSet(name);
    H5::DataSpace sp = ds.getSpace();
    const int rank = sp.getSimpleExtentNdims();
    if (rank < 1) self.fail(name, "expected an array");
    std::vector<hsize_t> dims(rank);
    sp.getSimpleExtentDims(dims.data());
    if (begin > end || end > dims[0])
      self.fail(name, "rows [" + std::to_string(begin) + ", " + std::to_string(end) + ") outside its " +
                          std::to_string(dims[0]) + " rows");
    const H5T_class_t cls = ds.getTypeClass();
    if ((cls == H5T_FLOAT) != std::is_floating_point_v<T> || (cls != H5T_FLOAT && cls != H5T_INTEGER))
      self.fail(name, "unexpected element type");
    hsize_t row = 1;
    for (int i = 1; i < rank; ++i) row *= dims[i];
    const std::size_t old = v.size();
    v.resize(old + (end - begin) * row);
    if (end == begin) return;
    std::vector<hsize_t> start(rank, 0), count(dims);
    start[0] = begin;
    count[0] = end - begin;
    sp.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
    H5::DataSpace mem(rank, count.data());
    ds.read(v.data() + old, memType<T>(), mem, sp);
  } catch (const H5::Exception& e) {
    self.fail(name, damaged(e));
  }
}

const H5::PredType& memOf(H5Elem e) {
  switch (e) {
    case H5Elem::F32: return memType<float>();
    case H5Elem::F64: return memType<double>();
    case H5Elem::I32: return memType<std::int32_t>();
    case H5Elem::I64: return memType<std::int64_t>();
    case H5Elem::U32: return memType<std::uint32_t>();
    case H5Elem::U64: return memType<std::uint64_t>();
  }
  return memType<float>();
}
const H5::PredType& fileOf(H5Elem e) {
  switch (e) {
    case H5Elem::F32: return fileType<float>();
    case H5Elem::F64: return fileType<double>();
    case H5Elem::I32: return fileType<std::int32_t>();
    case H5Elem::I64: return fileType<std::int64_t>();
    case H5Elem::U32: return fileType<std::uint32_t>();
    case H5Elem::U64: return fileType<std::uint64_t>();
  }
  return fileType<float>();
}


// HDF5's filters, as its library applies them on write (H5Zshuffle.c,
// H5Zdeflate.c, H5Zfletcher32.c + H5checksum.c), for H5Dwrite_chunk.
void shuffleBytes(const unsigned char* src, std::size_t n, std::size_t elem, unsigned char* dst) {
  const std::size_t count = n / elem;
  if (elem <= 1 || count <= 1) {
    std::memcpy(dst, src, n);
    return;
  }
  for (std::size_t b = 0; b < elem; ++b)
    for (std::size_t i = 0; i < count; ++i) dst[b * count + i] = src[i * elem + b];
  std::memcpy(dst + count * elem, src + count * elem, n - count * elem);  // leftover bytes
}

std::uint32_t fletcher32(const unsigned char* data, std::size_t n) {
  std::size_t len = n / 2;
  std::uint32_t sum1 = 0, sum2 = 0;
  while (len) {
    std::size_t t = len > 360 ? 360 : len;
    len -= t;
    do {
      sum1 += static_cast<std::uint32_t>((std::uint16_t(data[0]) << 8) | std::uint16_t(data[1]));
      data += 2;
      sum2 += sum1;
    } while (--t);
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  if (n % 2) {
    sum1 += static_cast<std::uint32_t>(std::uint16_t(*data) << 8);
    sum2 += sum1;
    sum1 = (sum1 & 0xffff) + (sum1 >> 16);
    sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  }
  sum1 = (sum1 & 0xffff) + (sum1 >> 16);
  sum2 = (sum2 & 0xffff) + (sum2 >> 16);
  return (sum2 << 16) | sum1;
}

/// shuffle, deflate, Fletcher32: one chunk's bytes as stored. Empty on failure.
std::vector<unsigned char> filterChunk(const unsigned char* raw, std::size_t n, std::size_t elem) {
  std::vector<unsigned char> shuffled(n);
  shuffleBytes(raw, n, elem, shuffled.data());
  uLongf zn = compressBound(static_cast<uLong>(n));
  std::vector<unsigned char> out(zn + 4);
  if (compress2(out.data(), &zn, shuffled.data(), static_cast<uLong>(n), kDeflateLevel) != Z_OK) return {};
  const std::uint32_t sum = fletcher32(out.data(), zn);
  for (int i = 0; i < 4; ++i) out[zn + static_cast<std::size_t>(i)] = static_cast<unsigned char>(sum >> (8 * i));
  out.resize(zn + 4);
  return out;
}

}  // namespace

void H5Group::readRows(const std::string& name, hsize_t b, hsize_t e, std::vector<float>& v) const {
  readRowsImpl(g_, *this, name, b, e, v);
}
void H5Group::readRows(const std::string& name, hsize_t b, hsize_t e, std::vector<std::int64_t>& v) const {
  readRowsImpl(g_, *this, name, b, e, v);
}
void H5Group::readRows(const std::string& name, hsize_t b, hsize_t e, std::vector<std::int32_t>& v) const {
  readRowsImpl(g_, *this, name, b, e, v);
}

hsize_t chunkRows(std::size_t row_bytes, hsize_t rows_hint) {
  hsize_t rows = std::max<hsize_t>(1, kChunkBytes / std::max<std::size_t>(1, row_bytes));
  if (rows_hint > 0) rows = std::min(rows, rows_hint);
  return rows;
}

H5RowWriter::H5RowWriter(H5Group& g, const std::string& name, H5Elem elem, std::vector<hsize_t> row_shape,
                         hsize_t rows_hint)
    : file_(g.file()), where_(g.child(name)), name_(name), mem_(memOf(elem)), row_shape_(std::move(row_shape)) {
  quietHdf5Thread();
  for (auto d : row_shape_) row_elems_ *= d;
  if (row_elems_ == 0) fail("internal: a row must hold at least one element");
  elem_size_ = mem_.getSize();
  chunk_ = chunkRows(row_elems_ * elem_size_, rows_hint);
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{chunk_};
  for (auto d : row_shape_) {
    dims.push_back(d);
    maxdims.push_back(d);
    chunk.push_back(d);
  }
  try {
    H5::DSetCreatPropList p = datasetProps();
    p.setChunk(static_cast<int>(chunk.size()), chunk.data());
    p.setShuffle();
    p.setDeflate(kDeflateLevel);
    p.setFletcher32();
    H5::DataSpace space(static_cast<int>(dims.size()), dims.data(), maxdims.data());
    ds_ = g.g_.createDataSet(name, fileOf(elem), space, p);
  } catch (const H5::Exception& e) {
    fail("cannot create dataset (" + e.getDetailMsg() + ")");
  }
  batch_rows_ = chunk_ * kRowWriterBatch;
  buf_.resize(batch_rows_ * row_elems_ * elem_size_);
}

H5RowWriter::~H5RowWriter() = default;

void H5RowWriter::fail(const std::string& what) const { semloc::fail(file_, where_ + ": " + what); }

void H5RowWriter::append(const void* data, std::size_t rows) {
  if (finished_) fail("internal: append after finish");
  const auto* src = static_cast<const unsigned char*>(data);
  const std::size_t row_bytes = row_elems_ * elem_size_;
  while (rows > 0) {
    const hsize_t take = std::min<hsize_t>(rows, batch_rows_ - buffered_);
    std::memcpy(buf_.data() + buffered_ * row_bytes, src, take * row_bytes);
    buffered_ += take;
    src += take * row_bytes;
    rows -= take;
    if (buffered_ == batch_rows_) flushBatch();
  }
}

void H5RowWriter::writeFiltered(hsize_t nrows) {
  std::vector<hsize_t> size{written_ + nrows}, start{written_}, count{nrows};
  for (auto d : row_shape_) {
    size.push_back(d);
    start.push_back(0);
    count.push_back(d);
  }
  ds_.extend(size.data());
  H5::DataSpace fsp = ds_.getSpace();
  fsp.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
  H5::DataSpace msp(static_cast<int>(count.size()), count.data());
  ds_.write(buf_.data(), mem_, msp, fsp);
}

void H5RowWriter::flushBatch() {
  const hsize_t nrows = buffered_;
  if (nrows == 0) return;
  const std::size_t chunk_bytes = chunk_ * row_elems_ * elem_size_;
  const std::size_t nchunks = (nrows + chunk_ - 1) / chunk_;
  quietHdf5Thread();
  try {
    if constexpr (std::endian::native != std::endian::little) {
      writeFiltered(nrows);  // the file types are little-endian: let HDF5 convert
    } else {
      // an edge chunk is stored whole, the rows past the end as the fill value (0)
      std::memset(buf_.data() + nrows * row_elems_ * elem_size_, 0, nchunks * chunk_bytes - nrows * row_elems_ * elem_size_);
      filtered_.resize(nchunks);
      parallelFor(nchunks, [&](std::size_t c) {
        filtered_[c] = filterChunk(buf_.data() + c * chunk_bytes, chunk_bytes, elem_size_);
      });
      std::vector<hsize_t> size{written_ + nrows}, offset{0};
      for (auto d : row_shape_) {
        size.push_back(d);
        offset.push_back(0);
      }
      ds_.extend(size.data());
      for (std::size_t c = 0; c < nchunks; ++c) {
        if (filtered_[c].empty()) fail("cannot compress a chunk (zlib)");
        offset[0] = written_ + c * chunk_;
        if (H5Dwrite_chunk(ds_.getId(), H5P_DEFAULT, 0, offset.data(), filtered_[c].size(), filtered_[c].data()) < 0)
          fail("cannot write dataset (disk full?)");
      }
    }
  } catch (const H5::Exception& e) {
    fail("cannot write dataset (disk full? " + e.getDetailMsg() + ")");
  }
  written_ += nrows;
  buffered_ = 0;
}

void H5RowWriter::finish() {
  if (finished_) return;
  quietHdf5Thread();
  flushBatch();
  finished_ = true;
  try {
    ds_.close();
  } catch (const H5::Exception& e) {
    fail("cannot write dataset (disk full? " + e.getDetailMsg() + ")");
  }
}

// ------------------------------------------------------------------ attributes

void H5Group::attr(const std::string& name, const std::string& v) {
  try {
    // fixed-length: stored in the object header, under its checksum (a
    // variable-length value would live in the unchecked global heap)
    auto t = fixedString(v.size());
    H5::Attribute a = g_.createAttribute(name, t, H5::DataSpace(H5S_SCALAR));
    std::string padded = v;
    padded.resize(t.getSize(), '\0');
    a.write(t, padded.data());
  } catch (const H5::Exception& e) {
    fail("@" + name, "cannot write attribute (" + e.getDetailMsg() + ")");
  }
}

void H5Group::attr(const std::string& name, std::int64_t v) {
  try {
    H5::Attribute a = g_.createAttribute(name, H5::PredType::STD_I64LE, H5::DataSpace(H5S_SCALAR));
    a.write(H5::PredType::NATIVE_INT64, &v);
  } catch (const H5::Exception& e) {
    fail("@" + name, "cannot write attribute (" + e.getDetailMsg() + ")");
  }
}

void H5Group::attr(const std::string& name, double v) {
  try {
    H5::Attribute a = g_.createAttribute(name, H5::PredType::IEEE_F64LE, H5::DataSpace(H5S_SCALAR));
    a.write(H5::PredType::NATIVE_DOUBLE, &v);
  } catch (const H5::Exception& e) {
    fail("@" + name, "cannot write attribute (" + e.getDetailMsg() + ")");
  }
}

bool H5Group::hasAttr(const std::string& name) const {
  quietHdf5Thread();
  const htri_t e = H5Aexists(g_.getId(), name.c_str());
  if (e < 0) fail("@" + name, "damaged metadata (cannot look up the attribute)");
  return e > 0;
}

std::string H5Group::attrString(const std::string& name) const {
  if (!hasAttr(name)) fail("@" + name, "missing attribute");
  try {
    H5::Attribute a = g_.openAttribute(name);
    if (a.getTypeClass() != H5T_STRING) fail("@" + name, "expected a string attribute");
    H5::StrType t = a.getStrType();
    // Variable-length strings (schema 2 files) live in HDF5's unchecked global
    // heap, which HDF5 1.10 reads past its end when damaged: not read at all.
    if (t.isVariableStr()) fail("@" + name, kOldStrings);
    const std::size_t width = t.getSize();
    if (width == 0 || width > (std::size_t{1} << 30)) fail("@" + name, "damaged string attribute");
    std::vector<char> buf(width);
    auto ft = fixedString(width);
    if (H5Aread(a.getId(), ft.getId(), buf.data()) < 0) fail("@" + name, "damaged string attribute");
    return std::string(buf.data(), strnlen(buf.data(), width));
  } catch (const H5::Exception& e) {
    fail("@" + name, "cannot read attribute (" + e.getDetailMsg() + ")");
  }
}

std::int64_t H5Group::attrInt(const std::string& name) const {
  if (!hasAttr(name)) fail("@" + name, "missing attribute");
  try {
    H5::Attribute a = g_.openAttribute(name);
    if (a.getTypeClass() != H5T_INTEGER) fail("@" + name, "expected an integer attribute");
    std::int64_t v = 0;
    a.read(H5::PredType::NATIVE_INT64, &v);
    return v;
  } catch (const H5::Exception& e) {
    fail("@" + name, "cannot read attribute (" + e.getDetailMsg() + ")");
  }
}

double H5Group::attrDouble(const std::string& name) const {
  if (!hasAttr(name)) fail("@" + name, "missing attribute");
  try {
    H5::Attribute a = g_.openAttribute(name);
    if (a.getTypeClass() != H5T_FLOAT && a.getTypeClass() != H5T_INTEGER)
      fail("@" + name, "expected a numeric attribute");
    double v = 0;
    a.read(H5::PredType::NATIVE_DOUBLE, &v);
    return v;
  } catch (const H5::Exception& e) {
    fail("@" + name, "cannot read attribute (" + e.getDetailMsg() + ")");
  }
}

// ------------------------------------------------------------------ files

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
