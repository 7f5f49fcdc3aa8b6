// fig5.svg of the grid report (semloc/grid_report.hpp): accuracy against K, the
// paper's Fig. 5.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "semloc/grid_report.hpp"
#include "semloc/svgplot.hpp"

namespace semloc {

namespace {

using Entry = GridEntry;

std::string classifierTitle(const std::string& c) {
  if (c == "svm") return "SVM classifier";
  if (c == "knn") return "k-NN classifier";
  return c + " classifier";
}

std::string fixed(double v, int d) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", d, v);
  return buf;
}

std::string fig5(const std::vector<Entry>& es, const std::string& title) {
  std::set<std::string> det_set, feat_set;
  std::set<long long> k_set;
  std::vector<std::string> classifiers;
  for (const auto& e : es) {
    if (std::find(classifiers.begin(), classifiers.end(), e.classifier) == classifiers.end())
      classifiers.push_back(e.classifier);
    if (e.global) continue;
    det_set.insert(e.detector);
    feat_set.insert(e.feature);
    k_set.insert(e.k);
  }
  std::sort(classifiers.begin(), classifiers.end(), classifierLess);
  std::vector<std::string> detectors(det_set.begin(), det_set.end());
  const std::vector<std::string> features(feat_set.begin(), feat_set.end());
  const std::vector<long long> ks(k_set.begin(), k_set.end());
  const bool no_local = detectors.empty();
  if (no_local) detectors.push_back("");

  // global reference lines, keyed by a label: the feature, plus the detector if it varies
  std::map<std::string, std::set<std::string>> global_dets;
  for (const auto& e : es)
    if (e.global) global_dets[e.feature].insert(e.detector);
  auto globalLabel = [&](const Entry& e) {
    return global_dets[e.feature].size() > 1 ? e.feature + " (" + e.detector + ")" : e.feature;
  };
  std::set<std::string> glabel_set;
  for (const auto& e : es)
    if (e.global) glabel_set.insert(globalLabel(e));
  const std::vector<std::string> glabels(glabel_set.begin(), glabel_set.end());
  auto globalIndex = [&](const std::string& l) {
    return static_cast<std::size_t>(std::find(glabels.begin(), glabels.end(), l) - glabels.begin());
  };
  const std::size_t nf = features.size();
  // reference lines: dark grey first, then palette colours after the features'
  auto globalColour = [&](std::size_t gi) {
    return gi == 0 ? std::string("#444444") : semloc::paletteColour(nf + gi - 1);
  };
  auto globalDash = [](std::size_t gi) {
    return std::string(gi % 2 ? "stroke-dasharray=\"2 3\"" : "stroke-dasharray=\"7 4\"");
  };

  // shared y range
  double lo = 1.0, hi = 0.0;
  for (const auto& e : es) {
    lo = std::min(lo, e.accuracy);
    hi = std::max(hi, e.accuracy);
  }
  // a little room so that points do not sit on the frame
  lo = std::max(0.0, std::floor((lo - 0.01) * 10.0) / 10.0);
  hi = std::min(1.0, std::ceil((hi + 0.01) * 10.0) / 10.0);
  if (hi - lo < 0.2) {
    if (hi < 1.0) hi = std::min(1.0, lo + 0.2);
    if (hi - lo < 0.2) lo = std::max(0.0, hi - 0.2);
  }
  const double ystep = hi - lo > 0.45 ? 0.1 : 0.05;

  const double pw = 300, ph = 190;                       // plot area
  const double ml = 54, mr = 44, mt = 30, mb = 46;       // inside a panel: row label on top
  const double cw = ml + pw + mr, chh = mt + ph + mb;    // panel cell size
  const double ox = 20, oy = 64;                         // grid origin
  const std::size_t ncols = std::max<std::size_t>(1, classifiers.size());
  const double width = ox * 2 + cw * static_cast<double>(ncols);
  const std::size_t n_legend = nf + glabels.size();
  // a legend entry: 170 px, or more for long labels (about 7 px a character at 12 px)
  std::size_t longest = 0;
  for (const auto& f : features) longest = std::max(longest, f.size());
  for (const auto& l : glabels) longest = std::max(longest, l.size() + 9);  // " (global)"
  const double item_w = std::max(170.0, 46.0 + 7.0 * static_cast<double>(longest));
  const std::size_t per_line = std::max<std::size_t>(1, static_cast<std::size_t>((width - 40) / item_w));
  const double legend_h = 30 + 20.0 * static_cast<double>((n_legend + per_line - 1) / per_line);
  const double height = oy + chh * static_cast<double>(detectors.size()) + legend_h;

  semloc::Svg svg(width, height);
  svg.title(title);
  svg.text(width / 2, 26, title, 16, "middle", "#000000", "bold");
  for (std::size_t c = 0; c < classifiers.size(); ++c)
    svg.text(ox + cw * static_cast<double>(c) + ml + pw / 2, 52, classifierTitle(classifiers[c]), 13,
             "middle", "#000000", "bold");

  for (std::size_t r = 0; r < detectors.size(); ++r) {
    const double py = oy + chh * static_cast<double>(r);
    svg.text(width / 2, py + 16,
             no_local ? "Global descriptors" : "Keypoint detection = " + detectors[r], 13, "middle",
             "#333333", "bold");
    for (std::size_t c = 0; c < classifiers.size(); ++c) {
      const std::string& cls = classifiers[c];
      const double x0 = ox + cw * static_cast<double>(c) + ml, y0 = py + mt;
      auto X = [&](std::size_t i) { return x0 + pw * (static_cast<double>(i) + 0.5) / static_cast<double>(ks.size()); };
      auto Y = [&](double v) { return y0 + ph * (hi - v) / (hi - lo); };
      svg.beginGroup("panel-" + (no_local ? std::string("global") : detectors[r]) + "-" + cls);
      svg.rect(x0, y0, pw, ph, "#ffffff", "#444444", 1.0);
      for (double v = lo; v <= hi + 1e-9; v += ystep) {
        svg.line(x0, Y(v), x0 + pw, Y(v), "#e3e3e3", 0.8);
        svg.line(x0 - 4, Y(v), x0, Y(v), "#444444", 1.0);
        svg.text(x0 - 7, Y(v) + 4, semloc::fmtNum(v, 2), 10, "end", "#333333");
      }
      for (std::size_t i = 0; i < ks.size(); ++i) {
        svg.line(X(i), y0 + ph, X(i), y0 + ph + 4, "#444444", 1.0);
        svg.text(X(i), y0 + ph + 16, std::to_string(ks[i]), 10, "middle", "#333333");
      }
      svg.text(x0 + pw / 2, y0 + ph + 32, "dictionary size K", 11, "middle", "#333333");
      svg.text(x0 - 40, y0 + ph / 2, "accuracy", 11, "middle", "#333333", "normal", -90);
      svg.rect(x0, y0, pw, ph, "none", "#444444", 1.0);

      bool any = false;
      for (const auto& e : es) {  // global reference lines
        if (!e.global || e.classifier != cls) continue;
        any = true;
        const std::string label = globalLabel(e);
        const std::size_t gi = globalIndex(label);
        svg.line(x0, Y(e.accuracy), x0 + pw, Y(e.accuracy), globalColour(gi), 1.6, globalDash(gi));
        // value label in the right margin, outside the data
        svg.text(x0 + pw + 4, Y(e.accuracy) - 1, label, 9, "start", globalColour(gi));
        svg.text(x0 + pw + 4, Y(e.accuracy) + 9, fixed(e.accuracy, 3), 9, "start", globalColour(gi));
      }
      for (std::size_t f = 0; f < nf; ++f) {
        std::vector<std::pair<double, double>> pts;
        for (std::size_t i = 0; i < ks.size(); ++i)
          for (const auto& e : es)
            if (!e.global && e.classifier == cls && e.detector == detectors[r] &&
                e.feature == features[f] && e.k == ks[i])
              pts.emplace_back(X(i), Y(e.accuracy));
        if (pts.empty()) continue;
        any = true;
        svg.polyline(pts, semloc::paletteColour(f), 1.8);
        for (const auto& [x, y] : pts)
          svg.marker(semloc::paletteMarker(f), x, y, 8, semloc::paletteColour(f));
      }
      if (!any) svg.text(x0 + pw / 2, y0 + ph / 2, "no results", 12, "middle", "#999999");
      svg.endGroup();
    }
  }

  // legend
  const double ly = oy + chh * static_cast<double>(detectors.size()) + 10;
  svg.rect(ox, ly, width - 2 * ox, legend_h - 16, "#fafafa", "#cccccc", 0.8);
  for (std::size_t i = 0; i < n_legend; ++i) {
    const double lx = ox + 14 + item_w * static_cast<double>(i % per_line);
    const double yy = ly + 20 + 20.0 * static_cast<double>(i / per_line);
    if (i < nf) {
      svg.line(lx, yy, lx + 30, yy, semloc::paletteColour(i), 1.8);
      svg.marker(semloc::paletteMarker(i), lx + 15, yy, 8, semloc::paletteColour(i));
      svg.text(lx + 38, yy + 4, features[i], 12);
    } else {
      const std::size_t gi = i - nf;
      svg.line(lx, yy, lx + 30, yy, globalColour(gi), 1.6, globalDash(gi));
      svg.text(lx + 38, yy + 4, glabels[gi] + " (global)", 12);
    }
  }
  return svg.str();
}

}  // namespace

// The paper's figure on the paper's configuration: bow, no pyramid, one feature
// (and the global descriptors' reference lines); the other encodings, pyramids
// and fusions are in results.md and fig5-encodings.svg.
std::string gridFigure(const Grid& g, const std::string& title) {
  std::vector<Entry> paper;
  for (const auto& e : g.runs)
    if (e.global || (e.encoding == "bow" && e.pyramid == "none" && e.feature.find('+') == std::string::npos))
      paper.push_back(e);
  return fig5(paper, title);
}

// The same figure with one line per feature x encoding x pyramid, the paper's
// configuration among them, when the grid has a run of another encoding, a
// pyramid or a fused feature.
std::string gridFigureEncodings(const Grid& g, const std::string& title) {
  bool any_new = false;
  std::vector<Entry> series;
  for (auto e : g.runs) {
    if (!e.global) {
      const bool paper = e.encoding == "bow" && e.pyramid == "none";
      any_new = any_new || !paper || e.feature.find('+') != std::string::npos;
      e.feature += " (" + e.encoding + (e.pyramid == "none" ? std::string() : ", " + e.pyramid) + ")";
    }
    series.push_back(std::move(e));
  }
  return any_new ? fig5(series, title) : std::string();
}

}  // namespace semloc
