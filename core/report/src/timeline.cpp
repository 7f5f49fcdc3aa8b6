// timeline.svg: the test walk as a strip chart (semloc/figures.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "semloc/error.hpp"
#include "semloc/figures.hpp"
#include "semloc/svgplot.hpp"

namespace semloc {

std::vector<Segment> runLengths(const std::vector<std::int32_t>& v) {
  std::vector<Segment> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (out.empty() || out.back().value != v[i]) out.push_back({i, i + 1, v[i]});
    else out.back().end = i + 1;
  }
  return out;
}

std::vector<Segment> errorRuns(const std::vector<std::int32_t>& truth, const std::vector<std::int32_t>& predicted) {
  if (truth.size() != predicted.size())
    throw Error("timeline: " + std::to_string(predicted.size()) + " predictions for " +
                std::to_string(truth.size()) + " frames");
  std::vector<Segment> out;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == predicted[i]) continue;
    if (!out.empty() && out.back().end == i) out.back().end = i + 1;
    else out.push_back({i, i + 1, 1});
  }
  return out;
}

std::string timelineAxis(const FrameTable& f) {
  const auto& t = f.timestamp;
  if (f.size() == 0 || t.size() != f.size()) return "frame";
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) return "frame";
    if (i > 0 && t[i] < t[i - 1]) return "frame";
  }
  return t.back() > t.front() ? "time" : "frame";
}

namespace {

/// 1, 2 or 5 times a power of ten, >= raw.
double niceStep(double raw) {
  if (!(raw > 0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m <= 1.0 ? 1.0 : m <= 2.0 ? 2.0 : m <= 5.0 ? 5.0 : 10.0) * p;
}

void checkLabels(const std::vector<std::int32_t>& v, std::size_t n, std::size_t classes, const char* what) {
  if (v.size() != n)
    throw Error(std::string("timeline: ") + std::to_string(v.size()) + " " + what + " labels for " +
                std::to_string(n) + " frames");
  for (std::size_t i = 0; i < n; ++i)
    if (v[i] < 0 || static_cast<std::size_t>(v[i]) >= classes)
      throw Error(std::string("timeline: ") + what + " label " + std::to_string(v[i]) + " of frame " +
                  std::to_string(i) + " is outside the " + std::to_string(classes) + " classes");
}

std::string framesAttr(const Segment& s) {
  return "data-frames=\"" + std::to_string(s.begin) + ":" + std::to_string(s.end) + "\"";
}

}  // namespace

std::string timelineSvg(const TimelineInput& t) {
  const std::size_t n = t.frames.size(), C = t.classes.size();
  if (n == 0) throw Error("timeline: no frames");
  if (C == 0) throw Error("timeline: no classes");
  checkLabels(t.frames.label, n, C, "truth");
  checkLabels(t.predicted, n, C, "predicted");
  if (t.raw) checkLabels(*t.raw, n, C, "unsmoothed");

  // frame i spans [bounds[i], bounds[i + 1]) along x
  const std::string axis = timelineAxis(t.frames);
  std::vector<double> bounds(n + 1);
  if (axis == "time") {
    std::vector<double> steps;
    for (std::size_t i = 0; i < n; ++i) bounds[i] = t.frames.timestamp[i] - t.frames.timestamp[0];
    for (std::size_t i = 1; i < n; ++i)
      if (bounds[i] > bounds[i - 1]) steps.push_back(bounds[i] - bounds[i - 1]);
    std::sort(steps.begin(), steps.end());
    bounds[n] = bounds[n - 1] + steps[steps.size() / 2];  // the last frame lasts a median step
  } else {
    for (std::size_t i = 0; i <= n; ++i) bounds[i] = static_cast<double>(i);
  }
  const double span = bounds[n];

  // wide enough for the title (~0.62 em a bold glyph), as confusion.svg
  const double W = std::max(960.0, 0.62 * 15.0 * static_cast<double>(t.title.size()) + 40.0);
  const double left = 170, right = 24, pw = W - left - right;
  auto X = [&](double b) { return left + pw * b / span; };

  struct Row {
    std::string id, label;
    bool errors;
    std::vector<Segment> segs;
  };
  const std::vector<std::int32_t>& classifier = t.raw ? *t.raw : t.predicted;
  std::vector<Row> rows;
  rows.push_back({"truth", "true class", false, runLengths(t.frames.label)});
  const auto raw_err = errorRuns(t.frames.label, classifier);
  auto count = [](const std::vector<Segment>& s) {
    std::size_t k = 0;
    for (const auto& g : s) k += g.end - g.begin;
    return k;
  };
  const std::size_t n_raw_err = count(raw_err);
  rows.push_back({"classifier", "classifier", false, runLengths(classifier)});
  rows.push_back({"classifier-errors", "errors (" + std::to_string(n_raw_err) + ")", true, raw_err});
  std::size_t n_sm_err = 0;
  const std::string sm_label = "smoothed" + (t.smoothing.empty() ? std::string() : " (" + t.smoothing + ")");
  if (t.raw) {
    const auto sm_err = errorRuns(t.frames.label, t.predicted);
    n_sm_err = count(sm_err);
    rows.push_back({"smoothed", sm_label, false, runLengths(t.predicted)});
    rows.push_back({"smoothed-errors", "errors (" + std::to_string(n_sm_err) + ")", true, sm_err});
  }
  const std::size_t changes = rows[0].segs.size() - 1;

  // layout: title, subtitle, rows, axis, legend
  const double class_h = 20, error_h = 10, gap = 6, top = 64;
  double y = top;
  std::vector<double> row_y;
  for (const auto& r : rows) {
    row_y.push_back(y);
    y += (r.errors ? error_h : class_h) + gap;
  }
  const double rows_end = y - gap;
  const double axis_y = rows_end + 6;

  // legend entries, wrapped
  struct Entry {
    double x, y;
    std::string text;
  };
  std::vector<Entry> legend;
  double lx = left, ly = axis_y + 56;
  for (std::size_t c = 0; c < C; ++c) {
    std::string s = t.classes.code[c];
    if (c < t.classes.name.size() && !t.classes.name[c].empty() && t.classes.name[c] != s)
      s += " " + t.classes.name[c];
    const double w = 18 + 6.2 * static_cast<double>(s.size()) + 14;
    if (lx + w > W - right && lx > left) lx = left, ly += 18;
    legend.push_back({lx, ly, s});
    lx += w;
  }
  const double H = ly + 14;

  Svg svg(W, H);
  svg.title(t.title + " - the walk");
  svg.text(W / 2, 22, t.title, 15, "middle", "#000000", "bold");
  std::string sub = std::to_string(n) + " test frames, " + std::to_string(changes) + " room change" +
                    (changes == 1 ? "" : "s") + "; classifier " + std::to_string(n_raw_err) + " error" +
                    (n_raw_err == 1 ? "" : "s");
  if (t.raw) sub += "; " + sm_label + " " + std::to_string(n_sm_err) + " error" + (n_sm_err == 1 ? "" : "s");
  svg.text(W / 2, 42, sub, 12, "middle", "#333333");

  for (std::size_t k = 0; k < rows.size(); ++k) {
    const Row& r = rows[k];
    const double h = r.errors ? error_h : class_h;
    svg.text(left - 8, row_y[k] + h / 2 + 4, r.label, r.errors ? 10 : 12, "end", r.errors ? "#b00000" : "#000000");
    svg.beginGroup(r.id);
    if (r.errors) svg.rect(left, row_y[k], pw, h, "#eeeeee");
    for (const Segment& s : r.segs) {
      const double x0 = X(bounds[s.begin]), x1 = X(bounds[s.end]);
      svg.rect(x0, row_y[k], x1 - x0, h, r.errors ? "#d62728" : paletteColour(static_cast<std::size_t>(s.value)),
               "none", 0.0, framesAttr(s));
    }
    svg.endGroup();
  }
  // room changes: where the true class changes, across every row
  svg.beginGroup("room-changes");
  for (std::size_t k = 1; k < rows[0].segs.size(); ++k) {
    const double x = X(bounds[rows[0].segs[k].begin]);
    svg.line(x, top - 3, x, rows_end + 3, "#333333", 0.7, "stroke-dasharray=\"3 2\"");
  }
  svg.endGroup();

  // x axis
  svg.line(left, axis_y, left + pw, axis_y, "#333333", 1.0);
  const double step = std::max(axis == "frame" ? 1.0 : 0.0, niceStep(span / 8.0));
  const int decimals = axis == "frame" || step >= 1.0 ? 0 : step >= 0.1 ? 1 : 2;
  for (int i = 0;; ++i) {
    const double v = step * i;
    if (v > span * (1 + 1e-9)) break;
    const double x = X(v);
    svg.line(x, axis_y, x, axis_y + 4, "#333333", 1.0);
    svg.text(x, axis_y + 16, fmtNum(v, decimals), 10, "middle", "#333333");
  }
  svg.text(left + pw / 2, axis_y + 32,
           axis == "time" ? "time since the first frame (s)" : "frame (test sequence order)", 11, "middle",
           "#333333");
  svg.beginGroup("legend");
  for (std::size_t c = 0; c < legend.size(); ++c) {
    svg.rect(legend[c].x, legend[c].y - 9, 12, 12, paletteColour(c));
    svg.text(legend[c].x + 17, legend[c].y + 1, legend[c].text, 11, "start");
  }
  svg.endGroup();
  svg.text(left - 8, legend.front().y + 1, "classes:", 11, "end", "#333333");
  return svg.str();
}

}  // namespace semloc
