#pragma once
// Shared by the h5_*.cpp files of core/io (not a public header): the storage
// constants, HDF5's error handling per thread, the registry of files being
// written, the element types and the fixed-length string type.
#include <H5Cpp.h>

#include <cstdint>
#include <string>
#include <vector>

#include "semloc/h5io.hpp"

namespace semloc::h5detail {

inline constexpr std::size_t kChunkBytes = 512 * 1024;  // uncompressed bytes per chunk (target)
inline constexpr int kDeflateLevel = 4;
// Attributes stay in their object header (checksummed), never in the
// "dense" fractal-heap storage HDF5 switches to beyond 8 by default.
inline constexpr unsigned kMaxCompactAttributes = 1000;

inline constexpr const char* kOldStrings =
    "variable-length strings: written by a semloc before schema 3 (or damaged); rerun the stage that wrote it";

// ---- write failures (h5_files.cpp)

/// Installs semloc's HDF5 error handler on the calling thread (once).
void quietHdf5Thread();
/// Point a file's descriptor at an anonymous in-memory file (see h5_files.cpp).
void discardWrites(hid_t fid);
void addWriter(hid_t fid);
/// False when the file was already discarded after a failed write.
bool removeWriter(hid_t fid);

// ---- filters (h5_filters.cpp)

/// Dataset creation properties: no timestamps, so equal content = equal bytes.
H5::DSetCreatPropList datasetProps();
/// shuffle, deflate, Fletcher32: one chunk's bytes as stored. Empty on failure.
std::vector<unsigned char> filterChunk(const unsigned char* raw, std::size_t n, std::size_t elem);

// ---- element and string types (h5_datasets.cpp)

template <class T> H5Elem elemOf();
template <> inline H5Elem elemOf<float>() { return H5Elem::F32; }
template <> inline H5Elem elemOf<double>() { return H5Elem::F64; }
template <> inline H5Elem elemOf<std::int32_t>() { return H5Elem::I32; }
template <> inline H5Elem elemOf<std::int64_t>() { return H5Elem::I64; }
template <> inline H5Elem elemOf<std::uint32_t>() { return H5Elem::U32; }
template <> inline H5Elem elemOf<std::uint64_t>() { return H5Elem::U64; }

/// The native (memory) type of an element type.
const H5::PredType& memOf(H5Elem e);
/// The file type of an element type: little-endian IEEE / two's complement,
/// independent of the writer.
const H5::PredType& fileOf(H5Elem e);
template <class T> const H5::PredType& memType() { return memOf(elemOf<T>()); }

/// A fixed-length UTF-8 string type of n bytes (at least 1), NUL-padded.
H5::StrType fixedString(std::size_t n);

}  // namespace semloc::h5detail
