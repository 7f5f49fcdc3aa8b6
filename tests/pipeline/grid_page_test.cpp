// The grid's index.html in a real browser: the real `make grid` on a tiny
// generated building (GRID_DETS=us GRID_FEATS=fpfh, two K, svm and knn, hmm
// smoothing), then headless Chromium loads the page (--dump-dom, --screenshot)
// and the test checks: no console line at all (and that the check catches a
// page with a script error), one table row per row of results.csv with the
// same values, the order of every sort fragment against results.csv sorted
// here, the rows a filter fragment leaves, an opened run's figure, hash and
// links, and screenshots that are not blank, Fig. 5's pixels among them.
// Skipped (with the reason) when Chromium is not installed
// (tools/install-deps --with-browser).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <regex>

#include "semloc/rgbd.hpp"
#include "test_support.hpp"

using namespace semloc::test;

namespace {

std::string chromium() {
  for (const char* c : {"chromium", "chromium-browser"}) {
    const auto r = run(std::string("command -v ") + c);
    if (r.exit_code == 0 && !r.output.empty()) return r.output.substr(0, r.output.find('\n'));
  }
  return "";
}

struct Load {
  std::string dom;                   // stdout of --dump-dom
  std::vector<std::string> console;  // the CONSOLE lines of its log
  std::string log;
};

/// One headless load of `url`. Every console message and uncaught error of the
/// page is a line with "CONSOLE" in Chromium's log; the rest (dbus, gpu) is noise.
Load browse(const TempDir& d, const std::string& url, const std::string& how) {
  static int n = 0;
  const std::string out = d / ("dom-" + std::to_string(++n) + ".html"), err = d / ("log-" + std::to_string(n) + ".txt");
  // (in a subshell: run() sends the command's stderr to its stdout)
  const auto r = run("(" + chromium() + " --headless --no-sandbox --disable-gpu --enable-logging=stderr --v=0 "
                     "--user-data-dir='" + (d / "profile") + "' " + how + " '" + url + "' > '" + out + "' 2> '" +
                     err + "')");
  Load l;
  l.log = readText(err);
  EXPECT_EQ(r.exit_code, 0) << url << "\n" << l.log;
  l.dom = readText(out);
  std::size_t b = 0;
  for (auto e = l.log.find('\n'); e != std::string::npos; b = e + 1, e = l.log.find('\n', b))
    if (l.log.substr(b, e - b).find("CONSOLE") != std::string::npos)
      l.console.push_back(l.log.substr(b, e - b));
  return l;
}

std::string unescape(std::string s) {
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&nbsp;", " "}, {"&amp;", "&"}}) {
    for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  }
  return s;
}

/// The rows of the results table in a dumped DOM: each cell's text.
std::vector<std::vector<std::string>> tableRows(const std::string& dom) {
  std::vector<std::vector<std::string>> rows;
  const auto t = dom.find("<table id=\"results\"");
  EXPECT_NE(t, std::string::npos) << "no results table";
  if (t == std::string::npos) return rows;
  const auto b = dom.find("<tbody>", t), e = dom.find("</tbody>", t);
  const std::string body = dom.substr(b, e - b);
  static const std::regex tr("<tr[^>]*>([\\s\\S]*?)</tr>"), td("<td[^>]*>([\\s\\S]*?)</td>"), tag("<[^>]*>");
  for (std::sregex_iterator r(body.begin(), body.end(), tr), end; r != end; ++r) {
    const std::string cells = (*r)[1];
    std::vector<std::string> row;
    for (std::sregex_iterator c(cells.begin(), cells.end(), td); c != end; ++c)
      row.push_back(unescape(std::regex_replace(std::string((*c)[1]), tag, "")));
    rows.push_back(row);
  }
  return rows;
}

/// results.csv: header, then rows (fields may be quoted).
std::vector<std::vector<std::string>> csvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string f;
  bool q = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (q) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') f += '"', ++i;
      else if (c == '"') q = false;
      else f += c;
    } else if (c == '"') {
      q = true;
    } else if (c == ',') {
      row.push_back(f), f.clear();
    } else if (c == '\n') {
      row.push_back(f), f.clear();
      rows.push_back(row), row.clear();
    } else {
      f += c;
    }
  }
  return rows;
}

/// The page's order (docs/pipeline.md): numbers as numbers, empty values last
/// either way, ties in results.csv's order.
std::vector<std::vector<std::string>> sorted(std::vector<std::vector<std::string>> rows, std::size_t c, bool numeric,
                                             bool desc) {
  std::stable_sort(rows.begin(), rows.end(), [&](const auto& a, const auto& b) {
    const std::string &x = a[c], &y = b[c];
    if (x.empty() || y.empty()) return !x.empty() && y.empty();
    if (numeric) return desc ? std::stod(x) > std::stod(y) : std::stod(x) < std::stod(y);
    return desc ? x > y : x < y;
  });
  return rows;
}

/// Where the run's panel begins in a 1400 pixel wide window (#run: 56 % of the width, on the right).
constexpr int kPanelLeft = 1400 - 56 * 14 + 4;

struct Pixels {
  long long non_white = 0, coloured = 0;
};

/// Non-white pixels and coloured ones (max - min channel > 60) of a PNG, in
/// columns [x0, x1) (x1 = 0: all).
Pixels pixels(const std::string& png, int x0 = 0, int x1 = 0) {
  const semloc::Image16 im = semloc::readImage(png);
  Pixels p;
  EXPECT_GE(im.channels, 3) << png;
  if (x1 == 0) x1 = im.width;
  for (int y = 0; y < im.height; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::uint16_t* v = &im.data[(static_cast<std::size_t>(y) * im.width + x) * im.channels];
      const int mx = std::max({v[0], v[1], v[2]}), mn = std::min({v[0], v[1], v[2]});
      p.non_white += mn < 250;
      p.coloured += mx - mn > 60;
    }
  return p;
}

}  // namespace

TEST(GridPage, ARealGridInHeadlessChromium) {
  if (chromium().empty())
    GTEST_SKIP() << "chromium is not installed (tools/install-deps --with-browser installs it)";
  TempDir d("grid-page");
  auto r = run(makePipeline(d, "--width 64 --height 48 --frames 24 --seed 3",
                            "THREADS=1 GRID_DETS=us GRID_FEATS=fpfh GRID_DICTS='8 12' GRID_CLS='svm knn' "
                            "GRID_SMOOTH=hmm GRID_GLOBAL= grid"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("index.html"), std::string::npos) << "grid names the page\n" << r.output;
  const fs::path grid = d.path() / "work/grid/demo";
  const std::string page = (grid / "index.html").string(), url = "file://" + page;
  const auto csv = csvRows(readText((grid / "results.csv").string()));
  ASSERT_EQ(csv.size(), 1u + 8u) << "2 K x 2 classifiers x (raw, hmm)";
  const std::vector<std::string> header = csv[0];
  const std::vector<std::vector<std::string>> data(csv.begin() + 1, csv.end());
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };

  // the page as it opens: nothing logged, the rows of results.csv with the same values, Fig. 5 inline
  const Load plain = browse(d, url, "--dump-dom");
  EXPECT_TRUE(plain.console.empty()) << plain.console.front();
  EXPECT_EQ(tableRows(plain.dom), data);
  EXPECT_NE(plain.dom.find("<figure id=\"fig5\"><svg"), std::string::npos);
  EXPECT_NE(plain.dom.find("Showing 8 of 8 rows."), std::string::npos);
  // the page is self-contained: it names no other server
  const std::string html = readText(page);
  for (const char* remote : {"src=\"http", "href=\"http", "https://", "//cdn", "@import"})
    EXPECT_EQ(html.find(remote), std::string::npos) << remote;

  // sorting: each fragment gives results.csv sorted here the same way
  struct Sort { const char* col; bool numeric, desc; };
  for (const Sort& s : {Sort{"balanced_accuracy", true, true}, Sort{"k", true, false}, Sort{"k", true, true},
                        Sort{"classifier", false, false}, Sort{"cv_accuracy", true, true}}) {
    const Load l = browse(d, url + "#sort=" + s.col + (s.desc ? ":desc" : ":asc"), "--dump-dom");
    EXPECT_TRUE(l.console.empty()) << l.console.front();
    EXPECT_EQ(tableRows(l.dom), sorted(data, col(s.col), s.numeric, s.desc)) << s.col << (s.desc ? " desc" : " asc");
  }
  // K 8 and 12 sort as numbers, not as text ("12" < "8")
  EXPECT_EQ(sorted(data, col("k"), true, false).front()[col("k")], "8");

  // filters: exactly the matching rows, in results.csv's order; with a sort, sorted
  {
    const Load l = browse(d, url + "#cls=knn&smooth=hmm", "--dump-dom");
    EXPECT_TRUE(l.console.empty()) << l.console.front();
    std::vector<std::vector<std::string>> want;
    for (const auto& row : data)
      if (row[col("classifier")] == "knn" && row[col("smooth")] == "hmm") want.push_back(row);
    ASSERT_EQ(want.size(), 2u);
    EXPECT_EQ(tableRows(l.dom), want);
    EXPECT_NE(l.dom.find("Showing 2 of 8 rows."), std::string::npos);
  }
  {
    const Load l = browse(d, url + "#sort=accuracy:asc&k=12&cls=svm,knn", "--dump-dom");
    std::vector<std::vector<std::string>> want;
    for (const auto& row : data)
      if (row[col("k")] == "12") want.push_back(row);
    EXPECT_EQ(tableRows(l.dom), sorted(want, col("accuracy"), true, false));
  }

  // clicks go through the fragment: a header twice (descending), a smoothing box unchecked
  {
    std::string clicked = readText(page);
    clicked.insert(clicked.rfind("</body>"),
                   "<script>var th = document.querySelector('th[data-col=\"balanced_accuracy\"]'); th.click();\n"
                   "setTimeout(function () { th.click(); }, 50);\n"
                   "setTimeout(function () { document.querySelector('fieldset[data-key=\"smooth\"] "
                   "input[value=\"hmm\"]').click(); }, 100);\n"
                   "setTimeout(function () { document.body.setAttribute('data-hash', location.hash); }, 200);"
                   "</script>\n");
    writeText((grid / "clicked.html").string(), clicked);
    const Load l = browse(d, "file://" + (grid / "clicked.html").string(), "--virtual-time-budget=5000 --dump-dom");
    EXPECT_TRUE(l.console.empty()) << l.console.front();
    EXPECT_NE(l.dom.find("data-hash=\"#sort=balanced_accuracy:desc&amp;smooth=none\""), std::string::npos)
        << l.dom.substr(l.dom.find("<body"), 200);
    std::vector<std::vector<std::string>> want;
    for (const auto& row : data)
      if (row[col("smooth")] == "none") want.push_back(row);
    EXPECT_EQ(tableRows(l.dom), sorted(want, col("balanced_accuracy"), true, true));
  }

  long long run_panel = 0;
  // an opened run (a smoothed one, the last row): its figure unpacked, its predictions' hash, links that resolve
  {
    const std::size_t n = data.size();
    const std::string report = data[n - 1][col("report")];
    ASSERT_NE(report.find("smooth-hmm"), std::string::npos) << report;
    const auto j = nlohmann::json::parse(readText((d.path() / report).string()));
    const Load l = browse(d, url + "#run=" + std::to_string(n), "--virtual-time-budget=10000 --dump-dom");
    EXPECT_TRUE(l.console.empty()) << l.console.front();
    const auto a = l.dom.find("<aside id=\"run\""), e = l.dom.find("</aside>", a);
    ASSERT_NE(a, std::string::npos);
    const std::string panel = l.dom.substr(a, e - a);
    EXPECT_EQ(panel.substr(0, panel.find('>')).find("hidden"), std::string::npos) << "the panel is open";
    EXPECT_NE(panel.find("<svg"), std::string::npos) << "the run's figure is unpacked\n" << panel.substr(0, 2000);
    EXPECT_EQ(panel.find("data-z"), std::string::npos) << "every packed part is unpacked";
    EXPECT_NE(panel.find(j["provenance"]["predictions"]["xxh3_64"].get<std::string>()), std::string::npos);
    EXPECT_NE(panel.find("model.h5"), std::string::npos) << "the model among the inputs";
    EXPECT_NE(panel.find("\"recipe\""), std::string::npos) << "the model's recipe";
    static const std::regex href("href=\"([^\"]+)\"");
    int links = 0;
    for (std::sregex_iterator h(panel.begin(), panel.end(), href), end; h != end; ++h, ++links)
      EXPECT_TRUE(fs::exists(grid / std::string((*h)[1]))) << (*h)[1];
    EXPECT_GE(links, 5) << "report.md, report.json, a figure, predictions, model";
    const std::string shot = d / "run.png";
    browse(d, url + "#run=" + std::to_string(n),
           "--virtual-time-budget=10000 --screenshot='" + shot + "' --window-size=1400,2000");
    run_panel = pixels(shot, kPanelLeft, 1400).coloured;
  }

  // the figures render: the screenshot is not blank, and Fig. 5 colours it (the same page without it does not)
  {
    const std::string shot = d / "page.png", bare_shot = d / "nofig.png";
    browse(d, url, "--screenshot='" + shot + "' --window-size=1400,2000");
    std::string nofig = html;
    const auto b = nofig.find("<figure id=\"fig5\">"), e = nofig.find("</figure>", b);
    ASSERT_NE(b, std::string::npos);
    nofig.erase(b, e + 9 - b);
    writeText((grid / "nofig.html").string(), nofig);
    browse(d, "file://" + (grid / "nofig.html").string(), "--screenshot='" + bare_shot + "' --window-size=1400,2000");
    const Pixels with = pixels(shot), without = pixels(bare_shot);
    EXPECT_GT(with.non_white, 20000) << "not blank";
    const long long page_right = pixels(shot, kPanelLeft, 1400).coloured;
    std::cout << "coloured pixels: page " << with.coloured << ", without Fig. 5 " << without.coloured
              << "; where the run's panel opens: closed " << page_right << ", open " << run_panel << "\n";
    // one feature's line and markers in two panels
    EXPECT_GT(with.coloured, without.coloured + 400) << "Fig. 5's coloured lines and markers";
    // the right of the page, with and without the run open: its confusion matrix
    EXPECT_GT(run_panel, page_right + 400) << "the run's confusion matrix in the panel";
  }

  // the negative control: the same check sees a page whose script fails
  {
    std::string broken = html;
    broken.insert(broken.rfind("</body>"), "<script>noSuchFunction();</script>\n");
    writeText((grid / "broken.html").string(), broken);
    const Load l = browse(d, "file://" + (grid / "broken.html").string(), "--dump-dom");
    ASSERT_EQ(l.console.size(), 1u) << l.log;
    EXPECT_NE(l.console[0].find("noSuchFunction"), std::string::npos) << l.console[0];
  }
}
