#include "semloc/svgplot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "semloc/error.hpp"

namespace semloc {

std::string xmlEscape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += ch;
    }
  }
  return out;
}

std::string fmtNum(double v, int decimals) {
  if (!std::isfinite(v)) throw Error("svg: non-finite number in a figure");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  // "-0.00" -> "0.00"
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

namespace {
std::string hexColour(double r, double g, double b) {
  auto c = [](double x) { return static_cast<int>(std::lround(std::clamp(x, 0.0, 255.0))); };
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c(r), c(g), c(b));
  return buf;
}
}  // namespace

std::string heatColour(double v) {
  v = std::clamp(v, 0.0, 1.0);
  // white (255,255,255) -> light blue (198,219,239) -> dark blue (8,48,107)
  const double lo[3] = {255, 255, 255}, mid[3] = {158, 202, 225}, hi[3] = {8, 48, 107};
  double rgb[3];
  for (int k = 0; k < 3; ++k)
    rgb[k] = v < 0.5 ? lo[k] + (mid[k] - lo[k]) * (v / 0.5)
                     : mid[k] + (hi[k] - mid[k]) * ((v - 0.5) / 0.5);
  return hexColour(rgb[0], rgb[1], rgb[2]);
}

std::string heatTextColour(double v) { return v > 0.55 ? "#ffffff" : "#000000"; }

std::string paletteColour(std::size_t i) {
  // Okabe-Ito, then a few Tableau colours
  static const char* kColours[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00",
                                   "#56b4e9", "#000000", "#8c564b", "#7f7f7f", "#bcbd22"};
  return kColours[i % (sizeof kColours / sizeof kColours[0])];
}

Marker paletteMarker(std::size_t i) {
  static const Marker kMarkers[] = {Marker::Circle,  Marker::Square, Marker::Triangle,
                                    Marker::Diamond, Marker::Cross,  Marker::TriangleDown};
  return kMarkers[i % 6];
}

Svg::Svg(double width, double height) : w_(width), h_(height) {}

void Svg::rect(double x, double y, double w, double h, const std::string& fill,
               const std::string& stroke, double stroke_width, const std::string& extra) {
  body_ += "<rect x=\"" + fmtNum(x) + "\" y=\"" + fmtNum(y) + "\" width=\"" + fmtNum(w) +
           "\" height=\"" + fmtNum(h) + "\" fill=\"" + fill + "\"";
  if (stroke != "none") body_ += " stroke=\"" + stroke + "\" stroke-width=\"" + fmtNum(stroke_width) + "\"";
  if (!extra.empty()) body_ += " " + extra;
  body_ += "/>\n";
}

void Svg::line(double x1, double y1, double x2, double y2, const std::string& stroke,
               double width, const std::string& extra) {
  body_ += "<line x1=\"" + fmtNum(x1) + "\" y1=\"" + fmtNum(y1) + "\" x2=\"" + fmtNum(x2) +
           "\" y2=\"" + fmtNum(y2) + "\" stroke=\"" + stroke + "\" stroke-width=\"" +
           fmtNum(width) + "\"";
  if (!extra.empty()) body_ += " " + extra;
  body_ += "/>\n";
}

void Svg::polyline(const std::vector<std::pair<double, double>>& pts, const std::string& stroke,
                   double width, const std::string& extra) {
  if (pts.size() < 2) return;
  body_ += "<polyline fill=\"none\" stroke=\"" + stroke + "\" stroke-width=\"" + fmtNum(width) +
           "\" stroke-linejoin=\"round\" points=\"";
  for (std::size_t i = 0; i < pts.size(); ++i)
    body_ += (i ? " " : "") + fmtNum(pts[i].first) + "," + fmtNum(pts[i].second);
  body_ += "\"";
  if (!extra.empty()) body_ += " " + extra;
  body_ += "/>\n";
}

void Svg::marker(Marker m, double cx, double cy, double size, const std::string& colour) {
  const double r = size / 2.0;
  auto poly = [&](const std::vector<std::pair<double, double>>& p) {
    body_ += "<polygon fill=\"" + colour + "\" stroke=\"#ffffff\" stroke-width=\"0.75\" points=\"";
    for (std::size_t i = 0; i < p.size(); ++i)
      body_ += (i ? " " : "") + fmtNum(cx + p[i].first) + "," + fmtNum(cy + p[i].second);
    body_ += "\"/>\n";
  };
  switch (m) {
    case Marker::Circle:
      body_ += "<circle cx=\"" + fmtNum(cx) + "\" cy=\"" + fmtNum(cy) + "\" r=\"" + fmtNum(r) +
               "\" fill=\"" + colour + "\" stroke=\"#ffffff\" stroke-width=\"0.75\"/>\n";
      break;
    case Marker::Square: poly({{-r, -r}, {r, -r}, {r, r}, {-r, r}}); break;
    case Marker::Triangle: poly({{0, -1.15 * r}, {1.15 * r, 0.85 * r}, {-1.15 * r, 0.85 * r}}); break;
    case Marker::TriangleDown: poly({{0, 1.15 * r}, {1.15 * r, -0.85 * r}, {-1.15 * r, -0.85 * r}}); break;
    case Marker::Diamond: poly({{0, -1.3 * r}, {1.3 * r, 0}, {0, 1.3 * r}, {-1.3 * r, 0}}); break;
    case Marker::Cross:
      line(cx - r, cy - r, cx + r, cy + r, colour, 2.0);
      line(cx - r, cy + r, cx + r, cy - r, colour, 2.0);
      break;
  }
}

void Svg::text(double x, double y, const std::string& s, double size, const std::string& anchor,
               const std::string& fill, const std::string& weight, double rotate) {
  body_ += "<text x=\"" + fmtNum(x) + "\" y=\"" + fmtNum(y) + "\" font-size=\"" + fmtNum(size, 1) +
           "\" text-anchor=\"" + anchor + "\" fill=\"" + fill + "\"";
  if (weight != "normal") body_ += " font-weight=\"" + weight + "\"";
  if (rotate != 0.0)
    body_ += " transform=\"rotate(" + fmtNum(rotate, 1) + " " + fmtNum(x) + " " + fmtNum(y) + ")\"";
  body_ += ">" + xmlEscape(s) + "</text>\n";
}

void Svg::beginGroup(const std::string& id) {
  body_ += "<g id=\"" + xmlEscape(id) + "\">\n";
  ++open_groups_;
}

void Svg::endGroup() {
  if (open_groups_ == 0) throw Error("svg: endGroup without beginGroup");
  body_ += "</g>\n";
  --open_groups_;
}

std::string Svg::str() const {
  if (open_groups_ != 0) throw Error("svg: unclosed group");
  std::string out = "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" +
                    fmtNum(w_, 0) + "\" height=\"" + fmtNum(h_, 0) + "\" viewBox=\"0 0 " +
                    fmtNum(w_, 0) + " " + fmtNum(h_, 0) +
                    "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n";
  if (!title_.empty()) out += "<title>" + xmlEscape(title_) + "</title>\n";
  out += "<rect x=\"0\" y=\"0\" width=\"" + fmtNum(w_, 0) + "\" height=\"" + fmtNum(h_, 0) +
         "\" fill=\"#ffffff\"/>\n";
  out += body_;
  out += "</svg>\n";
  return out;
}

}  // namespace semloc
