#include "semloc/h5io.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "semloc/error.hpp"

namespace semloc {

namespace {

struct QuietHdf5 {
  QuietHdf5() { H5::Exception::dontPrint(); }
};
const QuietHdf5 quiet_hdf5;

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

H5::StrType vlenString() {
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  t.setCset(H5T_CSET_UTF8);
  return t;
}

/// Dataset creation properties: no timestamps, so equal content = equal bytes.
H5::DSetCreatPropList datasetProps() {
  H5::DSetCreatPropList p;
  H5Pset_obj_track_times(p.getId(), false);
  return p;
}

H5::DataSpace simpleSpace(const std::vector<hsize_t>& dims) {
  return H5::DataSpace(static_cast<int>(dims.size()), dims.data());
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

template <class T>
void writeVec(H5::Group& g, const H5Group& self, const std::string& name, const std::vector<T>& v,
              std::vector<hsize_t> dims) {
  if (dims.empty()) dims = {static_cast<hsize_t>(v.size())};
  hsize_t n = std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>());
  if (n != v.size()) self.fail(name, "internal: shape does not match data size");
  try {
    H5::DataSet ds = g.createDataSet(name, fileType<T>(), simpleSpace(dims), datasetProps());
    if (n > 0) ds.write(v.data(), memType<T>());
  } catch (const H5::Exception& e) {
    self.fail(name, "cannot write dataset (" + e.getDetailMsg() + ")");
  }
}

template <class T>
void readVec(const H5::Group& g, const H5Group& self, const std::string& name, std::vector<T>& v,
             std::vector<hsize_t>* dims_out) {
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
    self.fail(name, "cannot read dataset (" + e.getDetailMsg() + ")");
  }
}

}  // namespace

#define SEMLOC_H5_VEC(T)                                                                        \
  void H5Group::write(const std::string& name, const std::vector<T>& v, std::vector<hsize_t> d) { \
    writeVec(g_, *this, name, v, std::move(d));                                                  \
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
  std::vector<const char*> ptrs;
  ptrs.reserve(v.size());
  for (const auto& s : v) ptrs.push_back(s.c_str());
  try {
    auto t = vlenString();
    H5::DataSet ds = g_.createDataSet(name, t, simpleSpace({v.size()}), datasetProps());
    if (!v.empty()) ds.write(ptrs.data(), t);
  } catch (const H5::Exception& e) {
    fail(name, "cannot write strings (" + e.getDetailMsg() + ")");
  }
}

void H5Group::writeString(const std::string& name, const std::string& s) {
  try {
    auto t = vlenString();
    H5::DataSet ds = g_.createDataSet(name, t, H5::DataSpace(H5S_SCALAR), datasetProps());
    const char* p = s.c_str();
    ds.write(&p, t);
  } catch (const H5::Exception& e) {
    fail(name, "cannot write string (" + e.getDetailMsg() + ")");
  }
}

void H5Group::read(const std::string& name, std::vector<std::string>& v) const {
  if (!has(name)) fail(name, "missing dataset");
  try {
    H5::DataSet ds = g_.openDataSet(name);
    if (ds.getTypeClass() != H5T_STRING) fail(name, "expected strings");
    H5::DataSpace sp = ds.getSpace();
    if (sp.getSimpleExtentNdims() != 1) fail(name, "expected a 1-D string array");
    hsize_t n = 0;
    sp.getSimpleExtentDims(&n);
    auto t = vlenString();
    std::vector<char*> ptrs(n, nullptr);
    v.clear();
    if (n == 0) return;
    ds.read(ptrs.data(), t);
    for (char* p : ptrs) v.emplace_back(p ? p : "");
    H5Dvlen_reclaim(t.getId(), sp.getId(), H5P_DEFAULT, ptrs.data());
  } catch (const H5::Exception& e) {
    fail(name, "cannot read strings (" + e.getDetailMsg() + ")");
  }
}

std::string H5Group::readString(const std::string& name) const {
  if (!has(name)) fail(name, "missing dataset");
  try {
    H5::DataSet ds = g_.openDataSet(name);
    if (ds.getTypeClass() != H5T_STRING) fail(name, "expected a string");
    std::string out;
    ds.read(out, ds.getStrType());
    return out;
  } catch (const H5::Exception& e) {
    fail(name, "cannot read string (" + e.getDetailMsg() + ")");
  }
}

std::vector<hsize_t> H5Group::dims(const std::string& name) const {
  if (!has(name)) fail(name, "missing dataset");
  H5::DataSpace sp = g_.openDataSet(name).getSpace();
  std::vector<hsize_t> d(sp.getSimpleExtentNdims());
  sp.getSimpleExtentDims(d.data());
  return d;
}

void H5Group::attr(const std::string& name, const std::string& v) {
  try {
    auto t = vlenString();
    H5::Attribute a = g_.createAttribute(name, t, H5::DataSpace(H5S_SCALAR));
    a.write(t, v);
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

bool H5Group::hasAttr(const std::string& name) const { return g_.attrExists(name); }

std::string H5Group::attrString(const std::string& name) const {
  if (!hasAttr(name)) fail("@" + name, "missing attribute");
  try {
    H5::Attribute a = g_.openAttribute(name);
    if (a.getTypeClass() != H5T_STRING) fail("@" + name, "expected a string attribute");
    std::string out;
    a.read(a.getStrType(), out);
    return out;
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
  namespace fs = std::filesystem;
  fs::path p(path_);
  if (p.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
  }
  tmp_ = path_ + ".tmp-" + std::to_string(::getpid());
  try {
    H5::FileCreatPropList fcpl;
    H5Pset_obj_track_times(fcpl.getId(), false);
    file_ = std::make_unique<H5::H5File>(tmp_, H5F_ACC_TRUNC, fcpl);
    root_ = std::make_unique<H5Group>(file_->openGroup("/"), path_, "/");
  } catch (const H5::Exception& e) {
    std::remove(tmp_.c_str());
    semloc::fail(path_, "cannot create (" + e.getDetailMsg() + ")");
  }
}

H5Writer::~H5Writer() {
  if (!committed_) {
    root_.reset();
    try {
      if (file_) file_->close();
    } catch (...) {
    }
    file_.reset();
    std::remove(tmp_.c_str());
  }
}

void H5Writer::commit() {
  try {
    root_.reset();
    file_->close();
    file_.reset();
  } catch (const H5::Exception& e) {
    std::remove(tmp_.c_str());
    semloc::fail(path_, "cannot finish writing (" + e.getDetailMsg() + ")");
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    std::remove(tmp_.c_str());
    semloc::fail(path_, "cannot rename temporary file into place");
  }
  committed_ = true;
}

H5Reader::H5Reader(std::string path) : path_(std::move(path)) {
  if (!std::filesystem::exists(path_)) semloc::fail(path_, "no such file");
  if (H5Fis_hdf5(path_.c_str()) <= 0) semloc::fail(path_, "not an HDF5 file");
  try {
    file_ = std::make_unique<H5::H5File>(path_, H5F_ACC_RDONLY);
    root_ = std::make_unique<H5Group>(file_->openGroup("/"), path_, "/");
  } catch (const H5::Exception& e) {
    semloc::fail(path_, "cannot open (" + e.getDetailMsg() + ")");
  }
}

void writeFileAtomic(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  fs::path p(path);
  if (p.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
  }
  std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      semloc::fail(path, "cannot write");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    semloc::fail(path, "cannot rename temporary file into place");
  }
}

}  // namespace semloc
