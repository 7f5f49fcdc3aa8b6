#pragma once
// A very small SVG writer for the report figures: shapes and text appended to
// a document, numbers printed with fixed decimals (deterministic bytes).
#include <string>
#include <utility>
#include <vector>

namespace semloc {

/// Escape &, <, >, " and ' for XML text and attribute values.
std::string xmlEscape(const std::string& s);
/// Fixed-point number with `decimals` digits ("C" formatting, "-0" printed as "0").
std::string fmtNum(double v, int decimals = 2);

/// Colour for a value in [0, 1] on a white -> dark blue ramp ("#rrggbb").
std::string heatColour(double v);
/// Text colour readable on heatColour(v).
std::string heatTextColour(double v);
/// i-th colour of a qualitative palette (colour-blind friendly, cycles).
std::string paletteColour(std::size_t i);

enum class Marker { Circle, Square, Triangle, Diamond, Cross, TriangleDown };
Marker paletteMarker(std::size_t i);

class Svg {
 public:
  Svg(double width, double height);

  /// Free-form attributes (`extra`) are appended verbatim: pass e.g.
  /// `stroke-dasharray="6 4"`; callers escape their own values.
  void rect(double x, double y, double w, double h, const std::string& fill,
            const std::string& stroke = "none", double stroke_width = 0.0,
            const std::string& extra = "");
  void line(double x1, double y1, double x2, double y2, const std::string& stroke,
            double width = 1.0, const std::string& extra = "");
  void polyline(const std::vector<std::pair<double, double>>& pts, const std::string& stroke,
                double width = 1.5, const std::string& extra = "");
  void marker(Marker m, double cx, double cy, double size, const std::string& colour);
  /// anchor: "start" | "middle" | "end". rotate: degrees about (x, y).
  void text(double x, double y, const std::string& s, double size = 12.0,
            const std::string& anchor = "start", const std::string& fill = "#000000",
            const std::string& weight = "normal", double rotate = 0.0);
  /// <title> of the document (shown by viewers), put first.
  void title(const std::string& s) { title_ = s; }
  /// Begin / end a group, e.g. to mark a panel: <g id="..."> ... </g>.
  void beginGroup(const std::string& id);
  void endGroup();

  std::string str() const;

 private:
  double w_, h_;
  std::string title_;
  std::string body_;
  int open_groups_ = 0;
};

}  // namespace semloc
