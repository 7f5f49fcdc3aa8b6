#include "semloc/pyramid.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "semloc/error.hpp"

namespace semloc {

namespace {

[[noreturn]] void bad(const std::string& spec, const std::string& why) {
  throw Error("--pyramid '" + spec + "': " + why +
              " (expected none, spm, or grids COLSxROWS[,COLSxROWS...] such as 1x1,2x2,1x3, optionally followed "
              "by +depth or +depth=E1,E2,... in metres)");
}

int smallInt(const std::string& spec, const std::string& d) {
  if (d.empty() || d.size() > 3 || d.find_first_not_of("0123456789") != std::string::npos || d[0] == '0')
    bad(spec, "'" + d + "' is not a whole number of cells in 1..999");
  return std::stoi(d);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (true) {
    const auto b = s.find(sep, a);
    out.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) return out;
    a = b + 1;
  }
}

std::string number(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  // the shortest text that reads back the same double
  for (int p = 1; p <= 17; ++p) {
    std::ostringstream s;
    s.precision(p);
    s << v;
    if (std::stod(s.str()) == v) return s.str();
  }
  return o.str();
}

int level(const PyramidGrid& g) {
  int l = 0;
  for (int m = std::max(g.cols, g.rows); m >= 2; m /= 2) ++l;
  return l;  // floor(log2(max(cols, rows)))
}

}  // namespace

Pyramid Pyramid::parse(const std::string& spec) {
  Pyramid p;
  if (spec == "none") return p;
  std::string grids = spec, depth;
  const auto plus = spec.find('+');
  if (plus != std::string::npos) {
    grids = spec.substr(0, plus);
    depth = spec.substr(plus + 1);
  }
  if (grids == "spm") grids = "1x1,2x2,1x3";
  if (grids.empty()) bad(spec, "no grid before '+'");
  for (const auto& g : split(grids, ',')) {
    const auto x = g.find('x');
    if (x == std::string::npos) bad(spec, "grid '" + g + "' is not COLSxROWS");
    PyramidGrid pg{smallInt(spec, g.substr(0, x)), smallInt(spec, g.substr(x + 1))};
    p.grids_.push_back(pg);
  }
  if (plus != std::string::npos) {
    if (depth == "depth") {
      p.edges_ = kDefaultDepthEdges;
    } else if (depth.rfind("depth=", 0) == 0) {
      for (const auto& e : split(depth.substr(6), ',')) {
        std::size_t used = 0;
        double v = 0;
        try {
          v = std::stod(e, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (e.empty() || used != e.size() || !std::isfinite(v) || v <= 0)
          bad(spec, "depth edge '" + e + "' is not a positive number of metres");
        if (!p.edges_.empty() && v <= p.edges_.back()) bad(spec, "depth edges must increase");
        p.edges_.push_back(v);
      }
    } else {
      bad(spec, "'+" + depth + "' is not +depth or +depth=E1,E2,...");
    }
  }
  if (p.cells() > 100000) bad(spec, std::to_string(p.cells()) + " cells (at most 100000)");
  return p;
}

std::string Pyramid::str() const {
  if (none()) return "none";
  std::string s;
  for (const auto& g : grids_) s += (s.empty() ? "" : ",") + std::to_string(g.cols) + "x" + std::to_string(g.rows);
  if (!edges_.empty()) {
    s += "+depth=";
    for (std::size_t i = 0; i < edges_.size(); ++i) s += (i ? "," : "") + number(edges_[i]);
  }
  return s;
}

std::size_t Pyramid::cells() const {
  std::size_t n = 0;
  for (const auto& g : grids_) n += static_cast<std::size_t>(g.cols) * static_cast<std::size_t>(g.rows);
  return n * (edges_.size() + 1);
}

std::vector<double> Pyramid::weights() const {
  int L = 0;
  for (const auto& g : grids_) L = std::max(L, level(g));
  std::vector<double> w;
  double sum = 0;
  for (const auto& g : grids_) {
    const int l = level(g);
    w.push_back(l == 0 ? std::ldexp(1.0, -L) : std::ldexp(1.0, -(L - l + 1)));
    sum += w.back();
  }
  for (auto& v : w) v /= sum;
  return w;
}

std::size_t Pyramid::cellOf(std::size_t g, const PixelPosition& p, int width, int height) const {
  std::size_t first = 0;
  for (std::size_t i = 0; i < g; ++i)
    first += static_cast<std::size_t>(grids_[i].cols) * static_cast<std::size_t>(grids_[i].rows);
  const auto& G = grids_[g];
  auto bin = [](double v, int n, int size) {
    const double b = std::floor(v * n / size);
    return b < 0 ? 0 : b >= n ? n - 1 : static_cast<int>(b);
  };
  const int c = bin(p.col, G.cols, width), r = bin(p.row, G.rows, height);
  std::size_t band = 0;
  while (band < edges_.size() && p.depth >= edges_[band]) ++band;
  return (first + static_cast<std::size_t>(r) * G.cols + c) * (edges_.size() + 1) + band;
}

PixelPosition keypointPosition(const float* xyz, std::int64_t index, const Camera& c) {
  PixelPosition p;
  p.depth = xyz[2];
  if (index >= 0) {
    const auto w = static_cast<std::int64_t>(c.width), n = w * static_cast<std::int64_t>(c.height);
    if (index >= n)
      throw Error("keypoint index " + std::to_string(index) + " is beyond the camera's " + std::to_string(c.width) +
                  " x " + std::to_string(c.height) + " pixels");
    p.col = double(index % w) + 0.5;
    p.row = double(index / w) + 0.5;
    return p;
  }
  const double x = xyz[0], y = xyz[1], z = xyz[2];
  if (!(z > 0) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
    throw Error("keypoint (" + number(x) + ", " + number(y) + ", " + number(z) +
                ") is not in front of the camera: no pixel to place it in a pyramid cell");
  p.col = c.fx * x / z + c.cx + 0.5;
  p.row = c.fy * y / z + c.cy + 0.5;
  return p;
}

void encodePyramid(const Encoder& encoder, const Pyramid& pyramid, const float* x, std::size_t rows,
                   std::size_t dim, const PixelPosition* pos, int width, int height, float* out) {
  const std::size_t e = encoder.dim();
  if (pyramid.none()) {
    encoder.encode(x, rows, out);
    return;
  }
  const std::size_t cells = pyramid.cells(), bands = pyramid.depthEdges().size() + 1;
  std::fill(out, out + cells * e, 0.f);
  if (rows == 0) return;
  const bool l1 = encoder.nonNegative();
  const auto w = pyramid.weights();
  std::vector<std::size_t> cell(rows);
  std::vector<float> buf, enc(e);
  std::size_t first = 0;
  for (std::size_t g = 0; g < pyramid.grids().size(); ++g) {
    const auto& G = pyramid.grids()[g];
    const std::size_t n = static_cast<std::size_t>(G.cols) * static_cast<std::size_t>(G.rows) * bands;
    std::vector<std::size_t> count(n, 0);
    for (std::size_t i = 0; i < rows; ++i) {
      cell[i] = pyramid.cellOf(g, pos[i], width, height) - first;
      ++count[cell[i]];
    }
    for (std::size_t c = 0; c < n; ++c) {
      if (count[c] == 0) continue;
      buf.clear();
      buf.reserve(count[c] * dim);
      for (std::size_t i = 0; i < rows; ++i)
        if (cell[i] == c) buf.insert(buf.end(), x + i * dim, x + (i + 1) * dim);
      encoder.encode(buf.data(), count[c], enc.data());
      const double scale = l1 ? w[g] * (double(count[c]) / double(rows)) : w[g];
      float* o = out + (first + c) * e;
      for (std::size_t j = 0; j < e; ++j) o[j] = static_cast<float>(double(enc[j]) * scale);
    }
    first += n;
  }
  if (!l1) {
    double ss = 0;
    for (std::size_t j = 0; j < cells * e; ++j) ss += double(out[j]) * double(out[j]);
    if (ss > 0) {
      const double inv = 1.0 / std::sqrt(ss);
      for (std::size_t j = 0; j < cells * e; ++j) out[j] = static_cast<float>(double(out[j]) * inv);
    }
  }
}

}  // namespace semloc
