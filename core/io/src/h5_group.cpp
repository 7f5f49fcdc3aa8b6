// An H5Group's groups and attributes: creating and opening child groups,
// scalar string / integer / double attributes (fixed-length strings, in the
// checksummed object header), and the error naming the file and object.
#include <hdf5.h>

#include <cstring>

#include "h5_internal.hpp"
#include "semloc/error.hpp"
#include "semloc/h5io.hpp"

namespace semloc {

using namespace h5detail;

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

}  // namespace semloc
