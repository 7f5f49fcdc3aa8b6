#pragma once
// A PCD file checked before PCL reads it. PCL 1.13's reader trusts the
// header: a binary_compressed file whose header promises more points than its
// data holds makes it read past its buffer (a crash), and an ascii line with
// the wrong number of values becomes a zero point that is not in the file,
// returned with success. checkPcd validates the header and that the body
// holds exactly what the header promises, in every encoding, and throws
// semloc::Error "<file>: <what is wrong>" otherwise. docs/fuzzing.md lists
// what is checked and why.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace semloc {

struct PcdField {
  std::string name;
  int size = 0;          // bytes: 1, 2, 4 or 8
  char type = 0;         // 'I', 'U' or 'F'
  std::uint32_t count = 1;
};

struct PcdInfo {
  std::vector<PcdField> fields;
  std::uint32_t width = 0, height = 0;
  std::uint64_t points = 0;       // == width * height
  std::string data;               // "ascii", "binary" or "binary_compressed"
  std::size_t data_offset = 0;    // first byte after the DATA line
  std::size_t point_size = 0;     // sum of size * count: bytes of one point
  std::size_t values_per_point = 0;  // sum of count: values on one ascii line
  const PcdField* field(const std::string& name) const;  // nullptr if absent
};

/// Check the bytes of a whole PCD file; `name` is the file named in errors.
/// Pure (no I/O): the fuzz target and the tests call it directly.
PcdInfo checkPcdBytes(std::string_view bytes, const std::string& name);

/// The same, handing back a binary_compressed body decompressed in `decoded`
/// (the file's layout: all values of a field, field after field), so a
/// reader need not decompress it a second time; `decoded` is left alone for
/// the other encodings.
PcdInfo checkPcdBytes(std::string_view bytes, const std::string& name, std::vector<char>* decoded);

/// Read `path` and checkPcdBytes it.
PcdInfo checkPcd(const std::string& path);

/// Read `path` into `bytes` and checkPcdBytes it (with `decoded` as above).
PcdInfo checkPcd(const std::string& path, std::string& bytes, std::vector<char>* decoded);

}  // namespace semloc
