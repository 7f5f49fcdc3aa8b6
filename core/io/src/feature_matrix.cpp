#include "semloc/feature_matrix.hpp"

#include <H5Cpp.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "semloc/error.hpp"

namespace semloc {

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

/// A field for a message: quoted, at most 40 characters, control bytes as '?'.
std::string shown(std::string_view s) {
  std::string out = "'";
  for (std::size_t i = 0; i < s.size() && i < 40; ++i)
    out += (static_cast<unsigned char>(s[i]) < 0x20 || s[i] == 0x7f) ? '?' : s[i];
  if (s.size() > 40) out += "...";
  return out + "'";
}

/// A number as a whole field (an optional leading '+' accepted), or nullopt.
std::optional<double> number(std::string_view s, bool* out_of_range = nullptr) {
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && (s.front() == '+' || s.front() == '-')) return std::nullopt;
  }
  if (s.empty()) return std::nullopt;
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ptr != s.data() + s.size()) return std::nullopt;
  if (r.ec == std::errc::result_out_of_range) {
    if (out_of_range) *out_of_range = true;
    return std::numeric_limits<double>::infinity();
  }
  if (r.ec != std::errc()) return std::nullopt;
  return v;
}

/// A value as float32, or "" and the reason it cannot be one.
std::string toFloat(double v, float& out) {
  if (!std::isfinite(v)) return "is not finite";
  const float f = static_cast<float>(v);
  if (!std::isfinite(f)) return "is beyond float32's range (|v| <= 3.4e38)";
  out = f;
  return {};
}

std::string valueText(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

std::vector<std::string_view> splitFields(std::string_view line) {
  std::vector<std::string_view> f;
  std::size_t a = 0;
  for (;;) {
    const std::size_t b = line.find(',', a);
    f.push_back(trim(line.substr(a, b == std::string_view::npos ? std::string_view::npos : b - a)));
    if (b == std::string_view::npos) break;
    a = b + 1;
  }
  return f;
}

/// Calls fn(line_number, line) for every line (CR of CRLF removed).
template <class Fn>
void forLines(std::string_view text, Fn&& fn) {
  std::size_t pos = 0, line = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view l = text.substr(pos, end - pos);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    fn(++line, l);
    pos = end + 1;
  }
}

std::string_view unquote(std::string_view id) {
  if (id.size() >= 2 && id.front() == '"' && id.back() == '"') return trim(id.substr(1, id.size() - 2));
  return id;
}

}  // namespace

// ------------------------------------------------------------------ CSV
FeatureRows parseFeatureCsv(std::string_view text, const std::string& name) {
  FeatureRows out;
  std::size_t fields_per_row = 0, first_line = 0;
  bool first = true;
  forLines(text, [&](std::size_t line, std::string_view l) {
    if (trim(l).empty()) return;
    const std::string at = name + ": line " + std::to_string(line);
    const auto f = splitFields(l);
    if (f.size() < 2)
      fail(at, "a row needs a frame id and at least one value, comma-separated; got one field " + shown(trim(l)));
    if (first) {
      first = false;
      first_line = line;
      fields_per_row = f.size();
      std::size_t numbers = 0, other = 0;
      for (std::size_t i = 1; i < f.size(); ++i) (number(f[i]) ? numbers : other) += 1;
      if (f[0].empty() || numbers == 0) return;  // a header line
      if (other > 0)
        for (std::size_t i = 1; i < f.size(); ++i)
          if (!number(f[i]))
            fail(at, "field " + std::to_string(i + 1) + " " + shown(f[i]) +
                         " is not a number (a header line has no numbers after its first field)");
    } else if (f.size() != fields_per_row) {
      fail(at, std::to_string(f.size()) + " fields, but line " + std::to_string(first_line) + " has " +
                   std::to_string(fields_per_row) + " (every row: the frame id, then " +
                   std::to_string(fields_per_row - 1) + " values)");
    }
    const std::string_view id = unquote(f[0]);
    if (id.empty()) fail(at, "empty frame id (field 1)");
    out.ids.emplace_back(id);
    out.lines.push_back(line);
    for (std::size_t i = 1; i < f.size(); ++i) {
      const std::string where = at + ", field " + std::to_string(i + 1);
      if (f[i].empty()) fail(where, "empty value");
      bool range = false;
      const auto v = number(f[i], &range);
      if (!v) fail(where, shown(f[i]) + " is not a number");
      if (range) fail(where, "value " + shown(f[i]) + " is beyond float32's range (|v| <= 3.4e38)");
      float x = 0;
      if (const auto why = toFloat(*v, x); !why.empty()) fail(where, "value " + shown(f[i]) + " " + why);
      out.values.data.push_back(x);
    }
  });
  if (out.ids.empty()) fail(name, first ? "no rows (empty file)" : "no rows (only a header line)");
  out.values.rows = out.ids.size();
  out.values.cols = fields_per_row - 1;
  return out;
}

// ------------------------------------------------------------------ npy
namespace {

/// The header dict of a .npy file: {'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }
class NpyHeader {
 public:
  NpyHeader(std::string_view text, std::string name) : s_(text), name_(std::move(name)) {}

  void parse() {
    ws();
    expect('{');
    for (;;) {
      ws();
      if (peek() == '}') break;
      const std::string key = str("a key");
      ws();
      expect(':');
      ws();
      if (key == "descr") {
        once(has_descr_, key);
        if (peek() != '\'' && peek() != '"')
          err("descr is not a string (a structured or record array is not a feature matrix)");
        descr = str("descr");
      } else if (key == "fortran_order") {
        once(has_order_, key);
        fortran = boolean();
      } else if (key == "shape") {
        once(has_shape_, key);
        shape = tuple();
      } else {
        err("unknown header key " + shown(key) + " (a .npy header has descr, fortran_order and shape)");
      }
      ws();
      if (peek() == ',') {
        ++p_;
        continue;
      }
      if (peek() == '}') break;
      err("expected ',' or '}' in the header at byte " + std::to_string(p_));
    }
    ++p_;
    ws();
    if (p_ != s_.size()) err("bytes after the header dict's '}'");
    if (!has_descr_ || !has_order_ || !has_shape_)
      err(std::string("header lacks ") + (!has_descr_ ? "descr" : !has_order_ ? "fortran_order" : "shape"));
  }

  std::string descr;
  bool fortran = false;
  std::vector<std::uint64_t> shape;

 private:
  [[noreturn]] void err(const std::string& what) const { fail(name_, ".npy header: " + what); }
  char peek() const { return p_ < s_.size() ? s_[p_] : '\0'; }
  void ws() {
    while (p_ < s_.size() && isSpace(s_[p_])) ++p_;
  }
  void expect(char c) {
    if (peek() != c) err(std::string("expected '") + c + "' at byte " + std::to_string(p_));
    ++p_;
  }
  void once(bool& seen, const std::string& key) {
    if (seen) err("key " + shown(key) + " given twice");
    seen = true;
  }
  std::string str(const char* what) {
    const char q = peek();
    if (q != '\'' && q != '"') err(std::string("expected ") + what + " (a quoted string) at byte " + std::to_string(p_));
    const std::size_t a = ++p_;
    while (p_ < s_.size() && s_[p_] != q) {
      if (s_[p_] == '\\' || s_[p_] == '\n') err("unexpected character in a string at byte " + std::to_string(p_));
      ++p_;
    }
    if (p_ >= s_.size()) err("unterminated string");
    return std::string(s_.substr(a, p_++ - a));
  }
  bool boolean() {
    if (s_.substr(p_, 4) == "True") return p_ += 4, true;
    if (s_.substr(p_, 5) == "False") return p_ += 5, false;
    err("fortran_order must be True or False");
  }
  std::vector<std::uint64_t> tuple() {
    expect('(');
    std::vector<std::uint64_t> v;
    for (;;) {
      ws();
      if (peek() == ')') break;
      if (peek() < '0' || peek() > '9') err("shape must be a tuple of non-negative integers");
      std::uint64_t x = 0;
      while (peek() >= '0' && peek() <= '9') {
        if (x > (std::uint64_t{1} << 50)) err("shape entry too large");
        x = x * 10 + static_cast<std::uint64_t>(s_[p_++] - '0');
      }
      if (peek() == 'L') ++p_;  // Python 2's long
      v.push_back(x);
      if (v.size() > 32) err("shape has too many dimensions");
      ws();
      if (peek() == ',') {
        ++p_;
        continue;
      }
      if (peek() != ')') err("shape must be a tuple of non-negative integers");
    }
    ++p_;
    return v;
  }

  std::string_view s_;
  std::string name_;
  std::size_t p_ = 0;
  bool has_descr_ = false, has_order_ = false, has_shape_ = false;
};

std::string shapeText(const std::vector<std::uint64_t>& s) {
  std::string t = "(";
  for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
  return t + (s.size() == 1 ? ",)" : ")");
}

}  // namespace

FeatureRows parseNpy(std::string_view b, const std::string& name) {
  static constexpr char kMagic[] = "\x93NUMPY";
  if (b.size() < 10 || b.substr(0, 6) != std::string_view(kMagic, 6))
    fail(name, "not a .npy file (it does not start with \\x93NUMPY)");
  const unsigned major = static_cast<unsigned char>(b[6]), minor = static_cast<unsigned char>(b[7]);
  if (major < 1 || major > 3 || minor != 0)
    fail(name, ".npy format version " + std::to_string(major) + "." + std::to_string(minor) +
                   ": this reader takes 1.0, 2.0 and 3.0");
  std::size_t start = 0, hlen = 0;
  auto byte = [&](std::size_t i) { return static_cast<std::size_t>(static_cast<unsigned char>(b[i])); };
  if (major == 1) {
    start = 10;
    hlen = byte(8) | byte(9) << 8;
  } else {
    if (b.size() < 12) fail(name, ".npy file too short for its header length");
    start = 12;
    hlen = byte(8) | byte(9) << 8 | byte(10) << 16 | byte(11) << 24;
  }
  if (hlen > b.size() - start)
    fail(name, ".npy header of " + std::to_string(hlen) + " bytes runs past the end of the file (" +
                   std::to_string(b.size()) + " bytes)");
  NpyHeader h(b.substr(start, hlen), name);
  h.parse();
  std::size_t item = 0;
  if (h.descr == "<f4") item = 4;
  else if (h.descr == "<f8") item = 8;
  else if (!h.descr.empty() && h.descr[0] == '>')
    fail(name, "big-endian data (descr " + shown(h.descr) + "): save it little-endian, e.g. a.astype('<f8')");
  else
    fail(name, "element type " + shown(h.descr) + ": this reader takes '<f4' (float32) and '<f8' (float64)");
  if (h.shape.size() != 2)
    fail(name, "shape " + shapeText(h.shape) + " has " + std::to_string(h.shape.size()) +
                   " dimensions; a feature matrix is 2-D (frames x dimension)");
  const std::uint64_t rows = h.shape[0], cols = h.shape[1];
  if (cols == 0) fail(name, "dimension 0 (shape " + shapeText(h.shape) + "): a frame needs at least one value");
  if (rows == 0) fail(name, "no rows (shape " + shapeText(h.shape) + ")");
  std::uint64_t n = 0, bytes = 0;
  const std::string_view data = b.substr(start + hlen);
  if (__builtin_mul_overflow(rows, cols, &n) || __builtin_mul_overflow(n, item, &bytes) || bytes != data.size())
    fail(name, "data holds " + std::to_string(data.size()) + " bytes, but shape " + shapeText(h.shape) + " of " +
                   h.descr + " needs " + (n == 0 || bytes == 0 ? std::string("more") : std::to_string(bytes)));
  FeatureRows out;
  out.values.rows = rows;
  out.values.cols = cols;
  out.values.data.resize(n);
  for (std::uint64_t r = 0; r < rows; ++r)
    for (std::uint64_t c = 0; c < cols; ++c) {
      const std::uint64_t k = h.fortran ? c * rows + r : r * cols + c;
      double v = 0;
      if (item == 4) {
        float f = 0;
        std::memcpy(&f, data.data() + k * 4, 4);
        v = f;
      } else {
        std::memcpy(&v, data.data() + k * 8, 8);
      }
      float x = 0;
      if (const auto why = toFloat(v, x); !why.empty())
        fail(name, "row " + std::to_string(r) + ", column " + std::to_string(c) + " (0-based): value " +
                       valueText(v) + " " + why);
      out.values.data[r * cols + c] = x;
    }
  return out;
}

// ------------------------------------------------------------------ ids
FeatureRows parseIdList(std::string_view text, const std::string& name) {
  FeatureRows out;
  forLines(text, [&](std::size_t line, std::string_view l) {
    const std::string_view id = trim(l);
    if (id.empty()) return;
    out.ids.emplace_back(id);
    out.lines.push_back(line);
  });
  if (out.ids.empty()) fail(name, "no frame ids (one per line)");
  return out;
}

// ------------------------------------------------------------------ HDF5
FeatureRows readFeatureH5(const std::string& path, const std::string& dataset, const std::string& ids_dataset) {
  H5::Exception::dontPrint();
  if (!std::filesystem::is_regular_file(path)) fail(path, "no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(path, "not an HDF5 file");
  FeatureRows out;
  std::string at = dataset;
  try {
    H5::H5File f(path, H5F_ACC_RDONLY);
    H5::DataSet ds;
    try {
      ds = f.openDataSet(dataset);
    } catch (const H5::Exception&) {
      std::string names;
      for (hsize_t i = 0; i < f.getNumObjs() && i < 20; ++i) names += (i ? ", " : "") + f.getObjnameByIdx(i);
      fail(path, "no dataset '" + dataset + "' (at the top level: " + (names.empty() ? "nothing" : names) + ")");
    }
    const H5T_class_t cls = ds.getTypeClass();
    if (cls != H5T_FLOAT && cls != H5T_INTEGER) fail(path, dataset + ": not a numeric dataset");
    H5::DataSpace sp = ds.getSpace();
    const int rank = sp.getSimpleExtentNdims();
    if (rank != 2)
      fail(path, dataset + ": " + std::to_string(rank) + " dimensions; a feature matrix is 2-D (frames x dimension)");
    hsize_t dims[2] = {0, 0};
    sp.getSimpleExtentDims(dims);
    if (dims[1] == 0) fail(path, dataset + ": dimension 0: a frame needs at least one value");
    if (dims[0] == 0) fail(path, dataset + ": no rows");
    if (dims[0] > (std::uint64_t{1} << 40) / dims[1]) fail(path, dataset + ": too large");
    out.values.rows = dims[0];
    out.values.cols = dims[1];
    out.values.data.resize(dims[0] * dims[1]);
    // blocks of about 8 MiB of float64, converted and checked value by value
    const hsize_t block = std::max<hsize_t>(1, (8u << 20) / (dims[1] * sizeof(double)));
    std::vector<double> buf;
    for (hsize_t r0 = 0; r0 < dims[0]; r0 += block) {
      const hsize_t nr = std::min(block, dims[0] - r0);
      buf.resize(nr * dims[1]);
      const hsize_t off[2] = {r0, 0}, cnt[2] = {nr, dims[1]};
      H5::DataSpace file_sp = ds.getSpace();
      file_sp.selectHyperslab(H5S_SELECT_SET, cnt, off);
      H5::DataSpace mem_sp(2, cnt);
      ds.read(buf.data(), H5::PredType::NATIVE_DOUBLE, mem_sp, file_sp);
      for (hsize_t i = 0; i < nr * dims[1]; ++i) {
        float x = 0;
        if (const auto why = toFloat(buf[i], x); !why.empty())
          fail(path, dataset + ": row " + std::to_string(r0 + i / dims[1]) + ", column " +
                         std::to_string(i % dims[1]) + " (0-based): value " + valueText(buf[i]) + " " + why);
        out.values.data[r0 * dims[1] + i] = x;
      }
    }
    if (!ids_dataset.empty()) {
      at = ids_dataset;
      H5::DataSet ids;
      try {
        ids = f.openDataSet(ids_dataset);
      } catch (const H5::Exception&) {
        fail(path, "no dataset '" + ids_dataset + "' (frame ids)");
      }
      if (ids.getTypeClass() != H5T_STRING) fail(path, ids_dataset + ": frame ids must be strings");
      H5::DataSpace isp = ids.getSpace();
      if (isp.getSimpleExtentNdims() != 1) fail(path, ids_dataset + ": frame ids must be a 1-D string array");
      hsize_t n = 0;
      isp.getSimpleExtentDims(&n);
      if (n != dims[0])
        fail(path, ids_dataset + ": " + std::to_string(n) + " frame ids for the " + std::to_string(dims[0]) +
                       " rows of " + dataset);
      const H5::StrType t = ids.getStrType();
      if (t.isVariableStr())
        fail(path, ids_dataset +
                       ": variable-length strings (semloc reads fixed-length ones only, which HDF5 checksums; "
                       "h5py: f.create_dataset(name, data=numpy.array(ids, dtype='S')), or give --ids FILE)");
      const std::size_t width = t.getSize();
      if (width == 0 || width > (std::size_t{1} << 30) / std::max<hsize_t>(n, 1))
        fail(path, ids_dataset + ": damaged string type");
      std::vector<char> sbuf(n * width);
      ids.read(sbuf.data(), t);
      for (hsize_t i = 0; i < n; ++i) {
        const char* s = sbuf.data() + i * width;
        const std::string_view id = trim(std::string_view(s, strnlen(s, width)));
        if (id.empty()) fail(path, ids_dataset + ": frame id " + std::to_string(i) + " (0-based) is empty");
        out.ids.emplace_back(id);
      }
    }
  } catch (const H5::Exception& e) {
    fail(path, at + ": cannot read (" + e.getDetailMsg() +
                   "; a filter HDF5 does not have, such as h5py's lzf, or a damaged file?)");
  }
  return out;
}

// ------------------------------------------------------------------ matching
Matrix alignRows(const Matrix& values, const std::vector<std::string>& ids, const std::vector<std::size_t>& lines,
                 const std::vector<std::string>& frame_ids, const std::string& ids_name, const std::string& what) {
  if (ids.empty()) {
    if (values.rows != frame_ids.size())
      fail(ids_name, std::to_string(values.rows) + " rows, but " + what + " has " +
                         std::to_string(frame_ids.size()) +
                         " frames (without frame ids the rows are taken in manifest order: give the ids)");
    return values;
  }
  if (ids.size() != values.rows)
    fail(ids_name, std::to_string(ids.size()) + " frame ids for a matrix of " + std::to_string(values.rows) + " rows");
  auto where = [&](std::size_t r) {
    return lines.empty() ? "row " + std::to_string(r) : "line " + std::to_string(lines[r]);
  };
  constexpr std::size_t kNpos = static_cast<std::size_t>(-1), kShown = 5;
  std::unordered_map<std::string, std::size_t> frame_of;
  frame_of.reserve(frame_ids.size());
  for (std::size_t i = 0; i < frame_ids.size(); ++i) frame_of.emplace(frame_ids[i], i);
  std::vector<std::size_t> row_of(frame_ids.size(), kNpos);
  std::vector<std::string> unknown, duplicate, missing;
  std::size_t n_unknown = 0, n_duplicate = 0, n_missing = 0;
  for (std::size_t r = 0; r < ids.size(); ++r) {
    const auto it = frame_of.find(ids[r]);
    if (it == frame_of.end()) {
      if (n_unknown++ < kShown) unknown.push_back(shown(ids[r]) + " (" + where(r) + ")");
    } else if (row_of[it->second] != kNpos) {
      if (n_duplicate++ < kShown)
        duplicate.push_back(shown(ids[r]) + " (" + where(row_of[it->second]) + " and " + where(r) + ")");
    } else {
      row_of[it->second] = r;
    }
  }
  for (std::size_t i = 0; i < frame_ids.size(); ++i)
    if (row_of[i] == kNpos && n_missing++ < kShown) missing.push_back(shown(frame_ids[i]));
  if (n_unknown + n_duplicate + n_missing > 0) {
    auto list = [](const std::vector<std::string>& v, std::size_t n) {
      std::string s;
      for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
      if (n > v.size()) s += " and " + std::to_string(n - v.size()) + " more";
      return s;
    };
    std::string msg = "frame ids do not match " + what + ":";
    std::string sep = " ";
    if (n_missing) msg += sep + std::to_string(n_missing) + " missing frame(s) with no row: " + list(missing, n_missing), sep = "; ";
    if (n_duplicate) msg += sep + std::to_string(n_duplicate) + " duplicate id(s): " + list(duplicate, n_duplicate), sep = "; ";
    if (n_unknown)
      msg += sep + std::to_string(n_unknown) + " unknown id(s), not frames of it: " + list(unknown, n_unknown);
    fail(ids_name, msg);
  }
  Matrix m;
  m.rows = frame_ids.size();
  m.cols = values.cols;
  m.data.resize(m.rows * m.cols);
  for (std::size_t i = 0; i < m.rows; ++i)
    std::memcpy(m.row(i), values.row(row_of[i]), m.cols * sizeof(float));
  return m;
}

}  // namespace semloc
