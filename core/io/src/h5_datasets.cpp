// Typed datasets of an H5Group: numeric arrays (written through H5RowWriter,
// read whole or by rows) and fixed-length string arrays with their XXH3
// digest; the element types they map to.
#include <algorithm>
#include <cstring>
#include <numeric>

#include "h5_internal.hpp"
#include "semloc/hash.hpp"
#include "semloc/h5io.hpp"

namespace semloc {

namespace h5detail {

const H5::PredType& memOf(H5Elem e) {
  switch (e) {
    case H5Elem::F32: return H5::PredType::NATIVE_FLOAT;
    case H5Elem::F64: return H5::PredType::NATIVE_DOUBLE;
    case H5Elem::I32: return H5::PredType::NATIVE_INT32;
    case H5Elem::I64: return H5::PredType::NATIVE_INT64;
    case H5Elem::U32: return H5::PredType::NATIVE_UINT32;
    case H5Elem::U64: return H5::PredType::NATIVE_UINT64;
  }
  return H5::PredType::NATIVE_FLOAT;
}

const H5::PredType& fileOf(H5Elem e) {
  switch (e) {
    case H5Elem::F32: return H5::PredType::IEEE_F32LE;
    case H5Elem::F64: return H5::PredType::IEEE_F64LE;
    case H5Elem::I32: return H5::PredType::STD_I32LE;
    case H5Elem::I64: return H5::PredType::STD_I64LE;
    case H5Elem::U32: return H5::PredType::STD_U32LE;
    case H5Elem::U64: return H5::PredType::STD_U64LE;
  }
  return H5::PredType::IEEE_F32LE;
}

/// A fixed-length UTF-8 string type of n bytes (at least 1), NUL-padded.
H5::StrType fixedString(std::size_t n) {
  H5::StrType t(H5::PredType::C_S1, std::max<std::size_t>(1, n));
  t.setCset(H5T_CSET_UTF8);
  t.setStrpad(H5T_STR_NULLPAD);
  return t;
}

}  // namespace h5detail

using namespace h5detail;

namespace {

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

/// The message of a failed read: almost always a chunk whose Fletcher32
/// checksum does not match (damaged bytes) or a truncated file.
std::string damaged(const H5::Exception& e) {
  return "cannot read dataset: damaged data (checksum mismatch or truncated file; " + e.getDetailMsg() + ")";
}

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

void H5Group::readRows(const std::string& name, hsize_t b, hsize_t e, std::vector<float>& v) const {
  readRowsImpl(g_, *this, name, b, e, v);
}
void H5Group::readRows(const std::string& name, hsize_t b, hsize_t e, std::vector<std::int64_t>& v) const {
  readRowsImpl(g_, *this, name, b, e, v);
}
void H5Group::readRows(const std::string& name, hsize_t b, hsize_t e, std::vector<std::int32_t>& v) const {
  readRowsImpl(g_, *this, name, b, e, v);
}

}  // namespace semloc
