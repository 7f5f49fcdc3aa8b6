#include "semloc/pcd_check.hpp"

#include <pcl/io/lzf.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "semloc/error.hpp"

namespace semloc {

const PcdField* PcdInfo::field(const std::string& n) const {
  for (const auto& f : fields)
    if (f.name == n) return &f;
  return nullptr;
}

namespace {

// Header keywords in the order PCL's writer emits them (and the PCD spec
// demands). VERSION, COUNT and VIEWPOINT are optional, the others required.
enum Key { kVersion, kFields, kSize, kType, kCount, kWidth, kHeight, kViewpoint, kPoints, kData, kNumKeys };
constexpr const char* kKeyName[kNumKeys] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                            "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};

// Largest WIDTH, HEIGHT or POINTS: PCL keeps them in 32-bit signed ints in places.
constexpr std::uint64_t kMaxDim = std::numeric_limits<std::int32_t>::max();
// Largest point: PCL keeps point_step in 32 bits; nothing real has 64 KiB points.
constexpr std::uint64_t kMaxPointSize = 1u << 16;

// Tokens of a line split like PCL's pcl::split(st, line, "\t\r ").
void splitTokens(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0, n = line.size();
  while (i < n) {
    while (i < n && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= n) break;
    std::size_t b = i;
    while (i < n && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    out.push_back(line.substr(b, i - b));
  }
}

// PCL's header reader trims a line (boost::trim: space \t \n \v \f \r at
// both ends) before splitting it: a line "\f# x" is a comment to it.
std::string_view trimmed(std::string_view line) {
  const char* ws = " \t\n\v\f\r";
  const auto b = line.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  return line.substr(b, line.find_last_not_of(ws) - b + 1);
}

// A token for a message: printable and at most 24 characters.
std::string shown(std::string_view t) {
  std::string s;
  for (char c : t.substr(0, 24)) s += (c >= 32 && c < 127) ? c : '?';
  if (t.size() > 24) s += "... (" + std::to_string(t.size()) + " characters)";
  return "'" + s + "'";
}

// A plain decimal (digits only) no larger than `max`.
bool plainDecimal(std::string_view t, std::uint64_t max, std::uint64_t& v) {
  if (t.empty() || t.size() > 19) return false;
  v = 0;
  for (char c : t) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + std::uint64_t(c - '0');
  }
  return v <= max;
}

std::uint64_t decimal(std::string_view t, std::uint64_t max, const char* key, const std::string& name) {
  std::uint64_t v = 0;
  bool digits = !t.empty();
  for (char c : t) digits &= c >= '0' && c <= '9';
  if (!digits) fail(name, std::string(key) + " " + shown(t) + " is not a plain decimal number");
  if (!plainDecimal(t, max, v))
    fail(name, std::string(key) + " " + shown(t) + " is too large (at most " + std::to_string(max) + ")");
  return v;
}

bool realNumber(std::string_view t) {
  double d = 0;
  auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), d);
  return ec == std::errc() && p == t.data() + t.size();
}

// One ascii value of a field, as PCL's reader would take it without making one up.
bool validValue(std::string_view t, const PcdField& f) {
  if (t == "nan" || t == "NaN" || t == "-nan" || t == "NAN") return f.type == 'F';
  if (f.type == 'F') return realNumber(t);
  if (f.type == 'I') {
    std::int64_t v = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size()) return false;
    if (f.size == 8) return true;
    const std::int64_t lim = std::int64_t(1) << (8 * f.size - 1);
    return v >= -lim && v < lim;
  }
  std::uint64_t v = 0;  // 'U'
  auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || p != t.data() + t.size()) return false;
  return f.size == 8 || v < (std::uint64_t(1) << (8 * f.size));
}

std::string count(std::uint64_t n, const char* what) { return std::to_string(n) + " " + what + (n == 1 ? "" : "s"); }

std::string promise(const PcdInfo& h) {
  return std::to_string(h.points) + " points (WIDTH " + std::to_string(h.width) + " x HEIGHT " +
         std::to_string(h.height) + ")";
}

void checkAscii(std::string_view body, const PcdInfo& h, const std::string& name, std::size_t header_lines) {
  std::vector<std::string_view> tok;
  std::vector<const PcdField*> field_of;  // field of each value on a line
  for (const auto& f : h.fields)
    for (std::uint32_t c = 0; c < f.count; ++c) field_of.push_back(&f);
  // Lines are numbered from the start of the file.
  std::size_t lineno = header_lines;
  std::uint64_t pts = 0;
  std::size_t pos = 0;
  while (pos < body.size()) {
    std::size_t nl = body.find('\n', pos);
    std::size_t end = nl == std::string_view::npos ? body.size() : nl;
    std::string_view line = body.substr(pos, end - pos);
    pos = nl == std::string_view::npos ? body.size() : nl + 1;
    ++lineno;
    if (line.empty()) continue;  // PCL skips empty lines (and only those)
    splitTokens(line, tok);
    if (pts == h.points) {
      if (tok.empty()) continue;  // trailing blanks after the last point: PCL stops before them
      fail(name, "header promises " + promise(h) + " but the ascii data has more lines (line " +
                     std::to_string(lineno) + " of the data is point " + std::to_string(pts + 1) + ")");
    }
    if (tok.size() != h.values_per_point)
      fail(name, "ascii data line " + std::to_string(lineno) + " (point " + std::to_string(pts + 1) + ") has " +
                     count(tok.size(), "value") + ", the header's FIELDS/COUNT need " +
                     std::to_string(h.values_per_point));
    for (std::size_t i = 0; i < tok.size(); ++i)
      if (!validValue(tok[i], *field_of[i]))
        fail(name, "ascii data line " + std::to_string(lineno) + " (point " + std::to_string(pts + 1) + "): " +
                       shown(tok[i]) + " is not a valid value of field '" + field_of[i]->name + "' (TYPE " +
                       field_of[i]->type + " SIZE " + std::to_string(field_of[i]->size) + ")");
    ++pts;
  }
  if (pts != h.points)
    fail(name, "header promises " + promise(h) + " but the ascii data holds " + count(pts, "line"));
}

std::uint32_t le32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return std::uint32_t(u[0]) | std::uint32_t(u[1]) << 8 | std::uint32_t(u[2]) << 16 | std::uint32_t(u[3]) << 24;
}

void checkCompressed(std::string_view body, const PcdInfo& h, const std::string& name, std::vector<char>* decoded) {
  if (body.size() < 8)
    fail(name, "binary_compressed data is " + count(body.size(), "byte") +
                   ", too short for its two sizes (8 bytes)");
  const std::uint32_t csize = le32(body.data()), usize = le32(body.data() + 4);
  const std::uint64_t want = h.points * h.point_size;
  if (usize != want)
    fail(name, "header promises " + promise(h) + " of " + std::to_string(h.point_size) + " bytes = " +
                   std::to_string(want) + " bytes but the binary_compressed data says it holds " +
                   std::to_string(usize) + " bytes uncompressed (" + std::to_string(usize / h.point_size) +
                   " points)");
  if (csize > body.size() - 8)
    fail(name, "binary_compressed data says it has " + std::to_string(csize) + " compressed bytes but the file has " +
                   std::to_string(body.size() - 8) + " after its sizes (truncated?)");
  if (csize == 0) fail(name, "binary_compressed data has 0 compressed bytes");
  std::vector<char> own;
  std::vector<char>& out = decoded ? *decoded : own;  // a caller's buffer keeps its pages from frame to frame
  out.resize(usize);
  const unsigned got = pcl::lzfDecompress(body.data() + 8, csize, out.data(), usize);
  if (got != usize)
    fail(name, "binary_compressed data does not decompress to the " + std::to_string(usize) +
                   " bytes it says it holds (got " + std::to_string(got) + ": corrupt or truncated)");
}

}  // namespace

PcdInfo checkPcdBytes(std::string_view bytes, const std::string& name) { return checkPcdBytes(bytes, name, nullptr); }

PcdInfo checkPcdBytes(std::string_view bytes, const std::string& name, std::vector<char>* decoded) {
  PcdInfo h;
  bool seen[kNumKeys] = {};
  int last = -1;
  std::vector<std::string_view> tok;
  std::vector<std::uint64_t> sizes, counts;
  std::vector<char> types;
  std::size_t pos = 0, lineno = 0;
  bool data = false;
  while (pos < bytes.size() && !data) {
    std::size_t nl = bytes.find('\n', pos);
    std::size_t end = nl == std::string_view::npos ? bytes.size() : nl;
    std::string_view line = bytes.substr(pos, end - pos);
    pos = nl == std::string_view::npos ? bytes.size() : nl + 1;
    ++lineno;
    if (line.empty()) continue;  // PCL skips empty lines
    splitTokens(trimmed(line), tok);
    if (tok.empty())
      fail(name, "header line " + std::to_string(lineno) +
                     " is blank but not empty (PCL ends the header there, before DATA)");
    if (tok[0][0] == '#') continue;  // comments, as PCL
    int key = -1;
    for (int k = 0; k < kNumKeys; ++k)
      if (tok[0] == kKeyName[k]) key = k;
    if (key < 0 && tok[0] == "COLUMNS") key = kFields;  // PCL's old name of FIELDS
    const std::string where = "header line " + std::to_string(lineno) + ": ";
    if (key < 0) {
      if (lineno == 1 && h.fields.empty())
        fail(name, "not a PCD file (starts with " + shown(tok[0]) + ", not a PCD header keyword)");
      fail(name, where + "unknown PCD header keyword " + shown(tok[0]));
    }
    if (seen[key]) fail(name, where + kKeyName[key] + " given twice");
    if (key < last)
      fail(name, where + kKeyName[key] + " after " + kKeyName[last] +
                     " (PCD header order: VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA)");
    // required keywords between the last one and this one
    for (int k = last + 1; k < key; ++k)
      if (k != kVersion && k != kCount && k != kViewpoint)
        fail(name, where + kKeyName[key] + " before " + kKeyName[k] + " (missing " + kKeyName[k] + ")");
    seen[key] = true;
    last = key;
    const std::size_t nv = tok.size() - 1;
    auto values = [&](std::size_t want) {
      if (nv != want)
        fail(name, where + kKeyName[key] + " has " + count(nv, "value") + ", FIELDS has " + count(want, "field"));
    };
    switch (key) {
      case kVersion:
        if (nv != 1) fail(name, where + "VERSION must have one value, not " + std::to_string(nv));
        break;
      case kFields:
        if (nv == 0) fail(name, where + "FIELDS lists no field");
        if (nv > 1024) fail(name, where + "FIELDS lists " + std::to_string(nv) + " fields (at most 1024)");
        for (std::size_t i = 1; i < tok.size(); ++i) h.fields.push_back({std::string(tok[i]), 0, 0, 1});
        break;
      case kSize:
        values(h.fields.size());
        for (std::size_t i = 0; i < nv; ++i) {
          std::uint64_t s = 0;
          if (!plainDecimal(tok[i + 1], 8, s) || (s != 1 && s != 2 && s != 4 && s != 8))
            fail(name, where + "SIZE of field '" + h.fields[i].name + "' is " + shown(tok[i + 1]) +
                           " (must be 1, 2, 4 or 8)");
          h.fields[i].size = int(s);
        }
        break;
      case kType:
        values(h.fields.size());
        for (std::size_t i = 0; i < nv; ++i) {
          auto t = tok[i + 1];
          auto& f = h.fields[i];
          if (t.size() != 1 || (t[0] != 'I' && t[0] != 'U' && t[0] != 'F'))
            fail(name, where + "TYPE of field '" + f.name + "' is " + shown(t) + " (must be I, U or F)");
          f.type = t[0];
          if (f.type == 'F' && f.size < 4)
            fail(name, where + "field '" + f.name + "' is TYPE F with SIZE " + std::to_string(f.size) +
                           " (a float is 4 or 8 bytes)");
        }
        break;
      case kCount:
        values(h.fields.size());
        for (std::size_t i = 0; i < nv; ++i) {
          std::uint64_t c = 0;
          if (!plainDecimal(tok[i + 1], kMaxPointSize, c) || c < 1)
            fail(name, where + "COUNT of field '" + h.fields[i].name + "' is " + shown(tok[i + 1]) +
                           " (must be a whole number from 1 to " + std::to_string(kMaxPointSize) + ")");
          h.fields[i].count = std::uint32_t(c);
        }
        break;
      case kWidth:
      case kHeight:
      case kPoints: {
        if (nv != 1) fail(name, where + kKeyName[key] + " must have one value, not " + std::to_string(nv));
        std::uint64_t v = decimal(tok[1], kMaxDim, kKeyName[key], name);
        if (key == kWidth) h.width = std::uint32_t(v);
        if (key == kHeight) h.height = std::uint32_t(v);
        if (key == kPoints) h.points = v;
        break;
      }
      case kViewpoint:
        if (nv != 7) fail(name, where + "VIEWPOINT has " + count(nv, "value") + ", not 7 (tx ty tz qw qx qy qz)");
        for (std::size_t i = 1; i < tok.size(); ++i) {
          double d = 0;
          auto [p, ec] = std::from_chars(tok[i].data(), tok[i].data() + tok[i].size(), d);
          if (ec != std::errc() || p != tok[i].data() + tok[i].size() || !std::isfinite(d))
            fail(name, where + "VIEWPOINT value " + shown(tok[i]) + " is not a finite number");
        }
        break;
      case kData:
        if (nv != 1 || (tok[1] != "ascii" && tok[1] != "binary" && tok[1] != "binary_compressed"))
          fail(name, where + "DATA must be ascii, binary or binary_compressed, not " +
                         (nv == 0 ? std::string("nothing") : shown(tok[1])));
        h.data = std::string(tok[1]);
        data = true;
        break;
    }
  }
  if (!data) {
    if (h.fields.empty()) fail(name, "not a PCD file (no FIELDS/DATA header)");
    for (int k = last + 1; k <= kData; ++k)
      if (k != kVersion && k != kCount && k != kViewpoint)
        fail(name, std::string("PCD header has no ") + kKeyName[k] + " line");
  }
  h.data_offset = pos;
  const std::size_t header_lines = lineno;
  // PCL 1.13 does not stop its header at DATA: it goes on reading lines as
  // header (a later FIELDS, COUNT, ... or DATA replaces the earlier one) up to
  // the first line that is neither empty, nor a comment, nor starts with a
  // keyword. Data that reads as a header line would make PCL see another file.
  while (pos < bytes.size()) {
    std::size_t nl = bytes.find('\n', pos);
    std::size_t end = nl == std::string_view::npos ? bytes.size() : nl;
    std::string_view line = bytes.substr(pos, end - pos);
    pos = nl == std::string_view::npos ? bytes.size() : nl + 1;
    ++lineno;
    if (line.empty()) continue;
    splitTokens(trimmed(line), tok);
    if (tok.empty()) break;
    if (tok[0][0] == '#') continue;
    bool keyword = tok[0].substr(0, 7) == "COLUMNS";
    for (const char* k : kKeyName) keyword |= tok[0].substr(0, std::strlen(k)) == k;
    if (keyword)
      fail(name, "line " + std::to_string(lineno) + ", after the DATA line, starts with " + shown(tok[0]) +
                     ": PCL would read it as more header");
    break;
  }
  for (const auto& f : h.fields) {
    h.point_size += std::size_t(f.size) * f.count;
    h.values_per_point += f.count;
  }
  if (h.point_size > kMaxPointSize)
    fail(name, "a point of the header's FIELDS is " + std::to_string(h.point_size) + " bytes (at most " +
                   std::to_string(kMaxPointSize) + ")");
  if (std::uint64_t(h.width) * h.height != h.points)
    fail(name, "header's POINTS " + std::to_string(h.points) + " is not WIDTH " + std::to_string(h.width) +
                   " x HEIGHT " + std::to_string(h.height));
  if (h.points == 0) fail(name, "header promises no points (WIDTH " + std::to_string(h.width) + " x HEIGHT " +
                                    std::to_string(h.height) + ")");

  const std::string_view body = bytes.substr(h.data_offset);
  if (h.data == "ascii") {
    checkAscii(body, h, name, header_lines);
  } else if (h.data == "binary") {
    // PCL's own writer pads binary files to whole pages: more bytes are fine, fewer are not.
    const std::uint64_t want = h.points * h.point_size;
    if (body.size() < want)
      fail(name, "header promises " + promise(h) + " of " + std::to_string(h.point_size) + " bytes = " +
                     std::to_string(want) + " bytes but the binary data holds " + count(body.size(), "byte") +
                     " (" + count(body.size() / h.point_size, "point") + ")");
  } else {
    if (h.points * h.point_size > std::numeric_limits<std::uint32_t>::max())
      fail(name, "header promises " + promise(h) + " of " + std::to_string(h.point_size) +
                     " bytes: more than binary_compressed can hold (4 GiB)");
    checkCompressed(body, h, name, decoded);
  }
  return h;
}

PcdInfo checkPcd(const std::string& path) {
  std::string bytes;
  return checkPcd(path, bytes, nullptr);
}

PcdInfo checkPcd(const std::string& path, std::string& bytes, std::vector<char>* decoded) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open point cloud file");
  in.seekg(0, std::ios::end);
  const std::streamoff n = in.tellg();
  if (n < 0) fail(path, "cannot read point cloud file");
  in.seekg(0);
  bytes.assign(static_cast<std::size_t>(n), '\0');
  if (!in.read(bytes.data(), n)) fail(path, "cannot read point cloud file");
  return checkPcdBytes(bytes, path, decoded);
}

}  // namespace semloc
