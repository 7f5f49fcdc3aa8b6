#include "semloc/frame_picture.hpp"

#include <cairo.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>

#include "semloc/error.hpp"
#include "semloc/files.hpp"
#include "semloc/svgplot.hpp"

namespace semloc {

namespace {

constexpr int kMargin = 10, kPanelGap = 24, kLabelW = 150, kBarLen = 160, kValueW = 120, kRowH = 22, kBarH = 14;
constexpr int kCaptionLine = 18, kTitleH = 26, kLegendRowH = 18, kLegendCols = 4, kLegendMax = 16;
constexpr const char* kFont = "DejaVu Sans";

Rgb hsv(double h, double s, double v) {
  const double c = v * s, hp = h * 6.0, x = c * (1.0 - std::fabs(std::fmod(hp, 2.0) - 1.0)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(hp) % 6) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  auto q = [&](double t) { return static_cast<std::uint8_t>(std::lround(std::clamp(t + m, 0.0, 1.0) * 255.0)); };
  return {q(r), q(g), q(b)};
}

struct CairoDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

void setColour(cairo_t* cr, const Rgb& c) { cairo_set_source_rgb(cr, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0); }

void text(cairo_t* cr, double x, double y, const std::string& s, double size, bool bold = false,
          const Rgb& c = {0, 0, 0}) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  setColour(cr, c);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, s.c_str());
}

/// The words of the frame by count (most first, then lower word), at most kLegendMax.
std::vector<std::pair<std::uint32_t, std::size_t>> legendWords(const FramePicture& p) {
  std::map<std::uint32_t, std::size_t> count;
  for (const auto& k : p.keypoints)
    if (k.described && k.word >= 0) ++count[static_cast<std::uint32_t>(k.word)];
  std::vector<std::pair<std::uint32_t, std::size_t>> v(count.begin(), count.end());
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  if (v.size() > kLegendMax) v.resize(kLegendMax);
  return v;
}

std::string clip(const std::string& s, std::size_t n) { return s.size() <= n ? s : s.substr(0, n - 1) + "."; }

}  // namespace

Rgb wordColour(std::uint32_t w) {
  const double h = std::fmod(static_cast<double>(w) * 0.6180339887498949, 1.0);
  static constexpr double kSat[3] = {0.95, 0.65, 0.8};
  static constexpr double kVal[3] = {0.95, 0.85, 0.65};
  return hsv(h, kSat[w % 3], kVal[(w / 3) % 3]);
}

Rgb responseColour(double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);  // dark violet -> yellow
  auto l = [&](double a, double b) { return static_cast<std::uint8_t>(std::lround(a + (b - a) * t)); };
  return {l(68, 253), l(1, 231), l(84, 37)};
}

std::pair<int, int> FrameLayout::centre(double u, double v) const {
  return {image_x + static_cast<int>(std::floor(u * scale)) + scale / 2,
          image_y + static_cast<int>(std::floor(v * scale)) + scale / 2};
}

FrameLayout frameLayout(const FramePicture& p) {
  FrameLayout l;
  l.scale = std::clamp((480 + p.width - 1) / std::max(p.width, 1), 1, 8);
  l.image_x = kMargin;
  l.image_y = kMargin;
  const int iw = p.width * l.scale, ih = p.height * l.scale;
  const int caption_h = static_cast<int>(p.caption.size()) * kCaptionLine + (p.caption.empty() ? 0 : 8);
  const int px = kMargin + iw + kPanelGap;
  l.truth_x = px + 6;
  l.bar_x = px + kLabelW;
  l.bar_len = kBarLen;
  l.bar_h = kBarH;
  int y = kMargin + kTitleH;
  for (std::size_t c = 0; c < p.scores.size(); ++c, y += kRowH) l.bar_y.push_back(y);
  double full = 1;
  bool unit = true;
  for (float s : p.scores) {
    if (!(s >= 0.f && s <= 1.f)) unit = false;
    if (std::isfinite(s)) full = std::max(full, static_cast<double>(std::fabs(s)));
  }
  l.bar_full = unit ? 1.0 : full;
  const auto legend = legendWords(p);
  y += p.scores.empty() ? 0 : 12;
  l.legend_x = px + 6;
  l.legend_y = y + kTitleH;
  const int legend_rows = legend.empty() ? 0 : (static_cast<int>(legend.size()) + kLegendCols - 1) / kLegendCols;
  const int panel_h = legend.empty() ? y : l.legend_y + legend_rows * kLegendRowH;
  // marks as large as the keypoints' spacing allows (a dense frame's would hide it)
  if (!p.keypoints.empty()) {
    const double spacing = std::sqrt(double(iw) * double(ih) / double(p.keypoints.size()));
    l.marker_radius = std::clamp(static_cast<int>(spacing / 2.5), 2, 4);
  }
  l.width = px + kLabelW + kBarLen + kValueW + kMargin;
  l.height = std::max(kMargin + ih + caption_h, panel_h) + kMargin;
  return l;
}

void writeFramePng(const std::string& path, const FramePicture& p) {
  const std::size_t n = static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height);
  if (p.width <= 0 || p.height <= 0 || p.rgb.size() != 3 * n || p.valid.size() != n)
    fail(path, "frame picture of " + std::to_string(p.width) + " x " + std::to_string(p.height) +
                   " pixels with " + std::to_string(p.rgb.size()) + " colour bytes and " +
                   std::to_string(p.valid.size()) + " validity flags");
  if (!p.scores.empty() && p.scores.size() != p.class_codes.size())
    fail(path, std::to_string(p.scores.size()) + " scores for " + std::to_string(p.class_codes.size()) + " classes");
  const FrameLayout l = frameLayout(p);
  std::unique_ptr<cairo_surface_t, CairoDeleter> surface(
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, l.width, l.height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    fail(path, std::string("cairo: ") + cairo_status_to_string(cairo_surface_status(surface.get())));
  cairo_surface_t* s = surface.get();
  {
    // white, then the frame's pixels, each a scale x scale block
    cairo_surface_flush(s);
    unsigned char* data = cairo_image_surface_get_data(s);
    const int stride = cairo_image_surface_get_stride(s);
    for (int y = 0; y < l.height; ++y) std::memset(data + std::size_t(y) * stride, 0xff, std::size_t(stride));
    for (int v = 0; v < p.height; ++v)
      for (int u = 0; u < p.width; ++u) {
        const std::size_t i = std::size_t(v) * p.width + u;
        const Rgb c = p.valid[i] ? Rgb{p.rgb[3 * i], p.rgb[3 * i + 1], p.rgb[3 * i + 2]} : kInvalidColour;
        const std::uint32_t px = 0xff000000u | (std::uint32_t(c[0]) << 16) | (std::uint32_t(c[1]) << 8) | c[2];
        for (int dy = 0; dy < l.scale; ++dy) {
          auto* row = reinterpret_cast<std::uint32_t*>(data + std::size_t(l.image_y + v * l.scale + dy) * stride);
          for (int dx = 0; dx < l.scale; ++dx) row[l.image_x + u * l.scale + dx] = px;
        }
      }
    cairo_surface_mark_dirty(s);
  }
  std::unique_ptr<cairo_t, CairoDeleter> ctx(cairo_create(s));
  cairo_t* cr = ctx.get();
  cairo_font_options_t* fo = cairo_font_options_create();
  cairo_font_options_set_antialias(fo, CAIRO_ANTIALIAS_GRAY);
  cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_NONE);
  cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_OFF);
  cairo_set_font_options(cr, fo);
  cairo_font_options_destroy(fo);

  // keypoints: the dropped ones' crosses first, the described ones' disks over them
  const double r = l.marker_radius;
  float rmin = 0, rmax = 0;
  for (std::size_t i = 0; i < p.keypoints.size(); ++i) {
    rmin = i ? std::min(rmin, p.keypoints[i].response) : p.keypoints[i].response;
    rmax = i ? std::max(rmax, p.keypoints[i].response) : p.keypoints[i].response;
  }
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_SQUARE);
  for (const auto& k : p.keypoints) {
    if (k.described) continue;
    const auto [x, y] = l.centre(k.u, k.v);
    cairo_new_path(cr);
    for (int pass = r < 3 ? 1 : 0; pass < 2; ++pass) {  // small marks: the white cross alone
      setColour(cr, pass ? Rgb{255, 255, 255} : Rgb{0, 0, 0});
      cairo_set_line_width(cr, pass ? 2.0 : 4.0);
      const double a = pass ? r : r + 1;
      cairo_move_to(cr, x - a + 1, y);
      cairo_line_to(cr, x + a - 1, y);
      cairo_move_to(cr, x, y - a + 1);
      cairo_line_to(cr, x, y + a - 1);
      cairo_stroke(cr);
    }
  }
  for (const auto& k : p.keypoints) {
    if (!k.described) continue;
    const auto [x, y] = l.centre(k.u, k.v);
    const Rgb c = p.k && k.word >= 0 ? wordColour(static_cast<std::uint32_t>(k.word))
                                     : responseColour(rmax > rmin ? (k.response - rmin) / double(rmax - rmin) : 1.0);
    cairo_new_path(cr);
    cairo_arc(cr, x, y, r, 0, 2 * M_PI);
    setColour(cr, c);
    if (r < 3) {  // small marks without their outline
      cairo_fill(cr);
      continue;
    }
    cairo_fill_preserve(cr);
    setColour(cr, {0, 0, 0});
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
  }

  // caption
  double cy = l.image_y + p.height * l.scale + 8 + 13;
  for (std::size_t i = 0; i < p.caption.size(); ++i, cy += kCaptionLine) text(cr, l.image_x, cy, p.caption[i], 13, i == 0);

  // bars
  const int px = l.truth_x - 6;
  if (!p.scores.empty()) {
    text(cr, px, kMargin + 16, p.scores_title, 13, true);
    cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
    for (std::size_t c = 0; c < p.scores.size(); ++c) {
      const int y = l.bar_y[c];
      const double sv = std::isfinite(p.scores[c]) ? p.scores[c] : 0.0;
      const int len = static_cast<int>(std::lround(l.bar_len * std::fabs(sv) / l.bar_full));
      setColour(cr, {235, 235, 235});  // the full-scale track
      cairo_rectangle(cr, l.bar_x, y, l.bar_len, l.bar_h);
      cairo_fill(cr);
      setColour(cr, static_cast<std::int32_t>(c) == p.predicted ? kPredictedBar
                    : sv < 0                                     ? Rgb{204, 121, 167}
                                                                 : kOtherBar);
      cairo_rectangle(cr, l.bar_x, y, len, l.bar_h);
      cairo_fill(cr);
      if (static_cast<std::int32_t>(c) == p.truth) {  // the true class: a black triangle
        setColour(cr, {0, 0, 0});
        cairo_move_to(cr, l.truth_x - 5, y + 1);
        cairo_line_to(cr, l.truth_x + 5, y + l.bar_h / 2.0);
        cairo_line_to(cr, l.truth_x - 5, y + l.bar_h - 1);
        cairo_close_path(cr);
        cairo_fill(cr);
      }
    }
    cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
    for (std::size_t c = 0; c < p.scores.size(); ++c) {
      const bool bold = static_cast<std::int32_t>(c) == p.predicted || static_cast<std::int32_t>(c) == p.truth;
      std::string label = p.class_codes[c];
      if (c < p.class_names.size() && p.class_names[c] != label) label += " " + clip(p.class_names[c], 14);
      text(cr, l.truth_x + 10, l.bar_y[c] + 12, label, 12, bold);
      std::string v = fmtNum(p.scores[c], 3);
      if (static_cast<std::int32_t>(c) == p.predicted) v += " pred";
      if (static_cast<std::int32_t>(c) == p.truth) v += " true";
      text(cr, l.bar_x + l.bar_len + 6, l.bar_y[c] + 12, v, 11, bold);
    }
  }
  // the words of the frame
  const auto legend = legendWords(p);
  if (!legend.empty()) {
    text(cr, px, l.legend_y - 8, "words (of K = " + std::to_string(p.k) + ") x keypoints", 12, true);
    for (std::size_t i = 0; i < legend.size(); ++i) {
      const int x = l.legend_x + static_cast<int>(i % kLegendCols) * 100;
      const int y = l.legend_y + static_cast<int>(i / kLegendCols) * kLegendRowH;
      cairo_new_path(cr);
      cairo_arc(cr, x + 5, y + 6, 5, 0, 2 * M_PI);
      setColour(cr, wordColour(legend[i].first));
      cairo_fill_preserve(cr);
      setColour(cr, {0, 0, 0});
      cairo_set_line_width(cr, 1.0);
      cairo_stroke(cr);
      text(cr, x + 14, y + 11, std::to_string(legend[i].first) + " x" + std::to_string(legend[i].second), 11);
    }
  }
  cairo_surface_flush(s);
  if (cairo_status(cr) != CAIRO_STATUS_SUCCESS) fail(path, std::string("cairo: ") + cairo_status_to_string(cairo_status(cr)));
  writeAtomically(path, [&](const std::string& tmp) {
    const cairo_status_t st = cairo_surface_write_to_png(s, tmp.c_str());
    if (st != CAIRO_STATUS_SUCCESS) fail(path, std::string("cannot write the PNG: ") + cairo_status_to_string(st));
  });
}

void writeKeypointsPly(const std::string& path, const std::vector<float>& xyz, const std::vector<Rgb>& colours,
                       const std::vector<std::int32_t>& words) {
  const std::size_t n = colours.size();
  if (xyz.size() != 3 * n || (!words.empty() && words.size() != n))
    fail(path, "PLY of " + std::to_string(n) + " colours, " + std::to_string(xyz.size()) + " coordinates and " +
                   std::to_string(words.size()) + " words");
  pcl::PCLPointCloud2 c;
  c.width = static_cast<std::uint32_t>(n);
  c.height = 1;
  c.is_dense = true;
  c.is_bigendian = false;
  auto field = [&](const char* name, std::uint32_t offset, std::uint8_t type) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    c.fields.push_back(f);
  };
  field("x", 0, pcl::PCLPointField::FLOAT32);
  field("y", 4, pcl::PCLPointField::FLOAT32);
  field("z", 8, pcl::PCLPointField::FLOAT32);
  field("rgb", 12, pcl::PCLPointField::FLOAT32);
  if (!words.empty()) field("word", 16, pcl::PCLPointField::INT32);
  c.point_step = words.empty() ? 16 : 20;
  c.row_step = c.point_step * c.width;
  c.data.assign(std::size_t(c.row_step), 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t* d = c.data.data() + i * c.point_step;
    std::memcpy(d, &xyz[3 * i], 12);
    const std::uint32_t rgb = (std::uint32_t(colours[i][0]) << 16) | (std::uint32_t(colours[i][1]) << 8) | colours[i][2];
    std::memcpy(d + 12, &rgb, 4);
    if (!words.empty()) std::memcpy(d + 16, &words[i], 4);
  }
  writeAtomically(path, [&](const std::string& tmp) {
    pcl::PLYWriter w;
    if (w.writeBinary(tmp, c, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), false) != 0)
      fail(path, "cannot write the PLY");
  });
}

}  // namespace semloc
