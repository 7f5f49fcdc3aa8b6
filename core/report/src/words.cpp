// words.svg: the words per room, and the one-way ANOVA F of each word
// (semloc/figures.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "semloc/error.hpp"
#include "semloc/figures.hpp"
#include "semloc/params.hpp"
#include "semloc/svgplot.hpp"

namespace semloc {

WordStatsBuilder::WordStatsBuilder(std::size_t classes, std::size_t dims)
    : classes_(classes), dims_(dims), n_(classes, 0), mean_(classes * dims, 0.0), m2_(classes * dims, 0.0) {}

void WordStatsBuilder::add(const float* row, std::int32_t label) {
  if (label < 0) return;
  if (static_cast<std::size_t>(label) >= classes_)
    throw Error("words: label " + std::to_string(label) + " outside the " + std::to_string(classes_) + " classes");
  const std::size_t c = static_cast<std::size_t>(label);
  const double n = static_cast<double>(++n_[c]);
  double* mean = mean_.data() + c * dims_;
  double* m2 = m2_.data() + c * dims_;
  for (std::size_t d = 0; d < dims_; ++d) {  // Welford
    const double x = row[d], delta = x - mean[d];
    mean[d] += delta / n;
    m2[d] += delta * (x - mean[d]);
  }
}

WordStats WordStatsBuilder::finish() const {
  WordStats s;
  s.classes = classes_;
  s.dims = dims_;
  s.class_frames = n_;
  s.mean = mean_;
  s.frames = std::accumulate(n_.begin(), n_.end(), std::size_t{0});
  std::size_t groups = 0;
  for (auto k : n_) groups += k > 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.f.assign(dims_, nan);
  if (groups >= 2 && s.frames > groups) {
    for (std::size_t d = 0; d < dims_; ++d) {
      double grand = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo, ssw = 0;
      for (std::size_t c = 0; c < classes_; ++c) {
        if (n_[c] == 0) continue;
        const double m = mean_[c * dims_ + d];
        grand += static_cast<double>(n_[c]) * m;
        lo = std::min(lo, m), hi = std::max(hi, m);
        ssw += m2_[c * dims_ + d];
      }
      grand /= static_cast<double>(s.frames);
      double ssb = 0;
      if (hi > lo)  // equal class means: exactly no spread between classes, whatever the rounding of `grand`
        for (std::size_t c = 0; c < classes_; ++c)
          if (n_[c] > 0) {
            const double e = mean_[c * dims_ + d] - grand;
            ssb += static_cast<double>(n_[c]) * e * e;
          }
      if (ssw == 0) {
        s.f[d] = ssb > 0 ? std::numeric_limits<double>::infinity() : nan;
      } else {
        s.f[d] = (ssb / static_cast<double>(groups - 1)) / (ssw / static_cast<double>(s.frames - groups));
      }
    }
  }
  s.ranking.resize(dims_);
  std::iota(s.ranking.begin(), s.ranking.end(), std::size_t{0});
  std::stable_sort(s.ranking.begin(), s.ranking.end(), [&](std::size_t a, std::size_t b) {
    const double fa = s.f[a], fb = s.f[b];
    if (std::isnan(fb)) return !std::isnan(fa);
    if (std::isnan(fa)) return false;
    return fa > fb;
  });
  return s;
}

std::size_t WordStats::topClass(std::size_t d) const {
  std::size_t best = classes;
  for (std::size_t c = 0; c < classes; ++c)
    if (class_frames[c] > 0 && (best == classes || mean[c * dims + d] > mean[best * dims + d])) best = c;
  return best == classes ? 0 : best;
}

double WordStats::scaled(std::size_t c, std::size_t d) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (class_frames[c] == 0) return nan;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t k = 0; k < classes; ++k)
    if (class_frames[k] > 0) lo = std::min(lo, mean[k * dims + d]), hi = std::max(hi, mean[k * dims + d]);
  const double m = mean[c * dims + d];
  if (lo >= 0) return hi > 0 ? m / hi : nan;
  return hi > lo ? (m - lo) / (hi - lo) : nan;
}

bool WordStats::signedValues() const {
  for (std::size_t c = 0; c < classes; ++c)
    if (class_frames[c] > 0)
      for (std::size_t d = 0; d < dims; ++d)
        if (mean[c * dims + d] < 0) return true;
  return false;
}

WordStats wordStats(const Matrix& h, const std::vector<std::int32_t>& labels, std::size_t classes) {
  if (labels.size() != h.rows)
    throw Error("words: " + std::to_string(labels.size()) + " labels for " + std::to_string(h.rows) + " rows");
  WordStatsBuilder b(classes, h.cols);
  for (std::size_t i = 0; i < h.rows; ++i) b.add(h.row(i), labels[i]);
  return b.finish();
}

WordStats wordStatsOfFile(const std::string& path, const ClassList& classes) {
  const HistogramReader r(path);
  const HistogramSet& h = r.header();
  if (h.classes.code != classes.code) {
    auto list = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
      return s;
    };
    fail(path, "its classes (" + list(h.classes.code) + ") are not those of the scored predictions (" +
                   list(classes.code) + ")");
  }
  WordStatsBuilder b(classes.size(), h.histograms.cols);
  const std::size_t n = h.frames.size(), block = 512;
  for (std::size_t a = 0; a < n; a += block) {
    const Matrix m = r.rows(a, std::min(n, a + block));
    for (std::size_t i = 0; i < m.rows; ++i) {
      try {
        b.add(m.row(i), h.frames.label[a + i]);
      } catch (const Error& e) {
        fail(path, std::string(e.what()) + " (frame " + std::to_string(a + i) + ")");
      }
    }
  }
  WordStats s = b.finish();
  if (s.frames == 0) fail(path, "no labelled frame: the words per room need the training frames' classes");
  s.encoding = h.encoding;
  bool pyramid = false;
  if (!h.recipe.empty()) {
    const Json j = Json::parse(h.recipe, nullptr, false);
    if (j.is_object() && j.contains("encoding") && j["encoding"].is_object() &&
        j["encoding"].value("pyramid", std::string("none")) != "none")
      pyramid = true;
  }
  s.words = (h.encoding == "bow" || h.encoding == "soft") && !pyramid;
  return s;
}

std::vector<std::size_t> wordsDrawn(const WordStats& s) {
  std::vector<std::size_t> d;
  if (s.dims <= kWordsDrawnAll) {
    d.resize(s.dims);
    std::iota(d.begin(), d.end(), std::size_t{0});
  } else {
    d.assign(s.ranking.begin(), s.ranking.begin() + static_cast<std::ptrdiff_t>(kWordsDrawn));
  }
  std::vector<std::size_t> rank(s.dims);
  for (std::size_t i = 0; i < s.dims; ++i) rank[s.ranking[i]] = i;
  // grouped by the class of the highest mean (never-firing dimensions last), most separating first
  auto group = [&](std::size_t k) {
    return std::isnan(s.scaled(s.topClass(k), k)) ? s.classes : s.topClass(k);
  };
  std::sort(d.begin(), d.end(), [&](std::size_t a, std::size_t b) {
    const std::size_t ga = group(a), gb = group(b);
    return ga != gb ? ga < gb : rank[a] < rank[b];
  });
  return d;
}

std::string wordsSvg(const WordStats& s, const ClassList& classes, const std::string& title) {
  if (classes.size() != s.classes) throw Error("words: the classes do not match the statistics");
  const std::vector<std::size_t> cols = wordsDrawn(s);
  const std::size_t m = cols.size(), C = s.classes;
  const std::string unit = s.words ? "word" : "dimension";
  const double cw = std::clamp(760.0 / static_cast<double>(std::max<std::size_t>(m, 1)), 3.0, 22.0);
  const double left = 200, right = 110, pw = cw * static_cast<double>(m);
  const double W = std::max({left + pw + right, 720.0, 0.62 * 15.0 * static_cast<double>(title.size()) + 40.0});
  const double rh = C <= 20 ? 18.0 : 12.0, top = 136, hm = rh * static_cast<double>(C);
  const double fh = 50, f_top = top + hm + 12;
  const double H = f_top + fh + 78;

  // the dimensions named above their column: all when there is room, else the listed top ones
  std::vector<bool> named(s.dims, cw >= 9.0);
  std::vector<std::size_t> rank(s.dims);
  for (std::size_t i = 0; i < s.dims; ++i) rank[s.ranking[i]] = i;
  if (cw < 9.0)
    for (std::size_t i = 0; i < std::min(kWordsListed, s.dims); ++i)
      if (!std::isnan(s.f[s.ranking[i]])) named[s.ranking[i]] = true;

  Svg svg(W, H);
  svg.title(title + " - words per room");
  svg.text(W / 2, 22, title, 15, "middle", "#000000", "bold");
  std::string what = "Mean training histogram per class (" + std::to_string(s.frames) + " frames): ";
  what += m == s.dims ? "all " + std::to_string(s.dims) + " " + unit + "s"
                      : "the " + std::to_string(m) + " most separating of " + std::to_string(s.dims) + " " + unit +
                            "s (one-way ANOVA F)";
  if (!s.encoding.empty()) what += ", encoding " + s.encoding;
  svg.text(W / 2, 42, what, 12, "middle", "#333333");
  svg.text(W / 2, 58,
           std::string("Each ") + unit + " (column) scaled over the classes: mean / its highest class mean" +
               (s.signedValues() ? " (columns with negative means: (mean - min) / (max - min))" : ""),
           11, "middle", "#333333");
  svg.text(W / 2, 73,
           "Columns grouped by the class of their highest mean, most separating first; bars: F over the "
           "training frames",
           11, "middle", "#333333");

  auto colX = [&](std::size_t j) { return left + cw * static_cast<double>(j); };
  svg.beginGroup("column-labels");
  for (std::size_t j = 0; j < m; ++j)
    if (named[cols[j]])
      svg.text(colX(j) + cw / 2 + 3, top - 4, std::to_string(cols[j]), cw >= 12 ? 9 : 8, "start",
               rank[cols[j]] < kWordsListed ? "#000000" : "#666666",
               rank[cols[j]] < kWordsListed ? "bold" : "normal", -90);
  svg.endGroup();
  svg.text(left - 8, top - 8, unit, 11, "end", "#333333", "bold");

  for (std::size_t c = 0; c < C; ++c) {
    std::string label = classes.code[c];
    if (c < classes.name.size() && !classes.name[c].empty() && classes.name[c] != label)
      label += " " + classes.name[c];
    label += " (" + std::to_string(s.class_frames[c]) + ")";
    svg.text(left - 8, top + rh * (static_cast<double>(c) + 0.5) + 4, label, rh >= 18 ? 11 : 9, "end",
             s.class_frames[c] ? "#000000" : "#999999");
  }
  svg.beginGroup("heatmap");  // column by column, each column's classes in order
  for (std::size_t j = 0; j < m; ++j)
    for (std::size_t c = 0; c < C; ++c) {
      const double v = s.scaled(c, cols[j]);
      svg.rect(colX(j), top + rh * static_cast<double>(c), cw, rh, std::isnan(v) ? "#e6e6e6" : heatColour(v));
    }
  svg.endGroup();
  // a line between the column groups (a class's words)
  for (std::size_t j = 1; j < m; ++j) {
    const bool ga = std::isnan(s.scaled(s.topClass(cols[j - 1]), cols[j - 1]));
    const bool gb = std::isnan(s.scaled(s.topClass(cols[j]), cols[j]));
    if (ga != gb || s.topClass(cols[j - 1]) != s.topClass(cols[j]))
      svg.line(colX(j), top, colX(j), top + hm, "#ff7f0e", 1.0);
  }
  svg.rect(left, top, pw, hm, "none", "#666666", 0.8);

  // F per column
  double fmax = 0;
  for (std::size_t d : cols)
    if (std::isfinite(s.f[d])) fmax = std::max(fmax, s.f[d]);
  svg.text(left - 8, f_top + fh / 2, "F", 11, "end", "#333333", "bold");
  svg.text(left - 8, f_top + fh / 2 + 13, "max " + fmtNum(fmax, fmax >= 100 ? 0 : 2), 9, "end", "#333333");
  svg.beginGroup("f");
  for (std::size_t j = 0; j < m; ++j) {
    const double f = s.f[cols[j]];
    if (std::isnan(f)) continue;
    const double h = std::isinf(f) ? fh : fmax > 0 ? fh * f / fmax : 0.0;
    svg.rect(colX(j) + (cw >= 4 ? 0.5 : 0.0), f_top + fh - h, cw >= 4 ? cw - 1.0 : cw, h,
             std::isinf(f) ? "#b00000" : "#555555");
  }
  svg.endGroup();
  svg.line(left, f_top + fh, left + pw, f_top + fh, "#333333", 0.8);

  // colour bar
  const double bx = left + pw + 24, bh = std::min(hm, 120.0);
  for (int i = 0; i < 20; ++i) {
    const double v = 1.0 - (i + 0.5) / 20;
    svg.rect(bx, top + bh * i / 20, 14, bh / 20 + 0.3, heatColour(v));
  }
  svg.rect(bx, top, 14, bh, "none", "#666666", 0.8);
  for (double v : {1.0, 0.5, 0.0}) svg.text(bx + 18, top + bh * (1.0 - v) + 4, fmtNum(v, 1), 10, "start");
  svg.text(bx, top - 8, "scaled", 10, "start", "#333333");

  std::string foot = "Grey: a " + unit + " no class uses (all means 0) or a class without training frames.";
  svg.text(left, f_top + fh + 22, foot, 10, "start", "#555555");
  std::string top_list = "Most separating: ";
  for (std::size_t i = 0; i < std::min<std::size_t>(5, s.dims); ++i) {
    const std::size_t d = s.ranking[i];
    if (std::isnan(s.f[d])) break;
    top_list += (i ? ", " : "") + unit + " " + std::to_string(d) + " (" + classes.code[s.topClass(d)] + ", F " +
                (std::isinf(s.f[d]) ? std::string("inf") : fmtNum(s.f[d], 1)) + ")";
  }
  svg.text(left, f_top + fh + 38, top_list, 10, "start", "#555555");
  return svg.str();
}

}  // namespace semloc
