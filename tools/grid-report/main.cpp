// grid-report: the whole detector x feature x K x classifier grid in one place.
//
//   grid-report --out-dir DIR [--reports-from LIST] [--title T] [--missing-ok | --gaps]
//               [--runs-dir RUNS] report.json...
//
// Reads score's report.json files (each must carry its "run" record,
// semloc/run_info.hpp) and writes DIR/results.csv, DIR/results.md and
// DIR/fig5.svg (the paper's configuration), with DIR/fig5-encodings.svg when
// the grid has runs of other encodings, pyramids or fused features, and
// DIR/index.html, the grid as one self-contained page for a browser: the
// table (sortable, filterable, the view in the URL fragment), Fig. 5, and per
// row the run's figures, provenance and links (results.csv, the file Make
// tracks, last). The tables and the
// figure are semloc/grid_report.hpp (core/report); this is its command line.
//
// Gaps: with --missing-ok or --gaps, a report that does not exist is looked up
// as a gap: a stage that fails because the data cannot support the
// computation leaves <its output>.gap holding one line, the cause. The *.gap
// files directly in the missing report's ancestor folders, up to the run
// folder (--runs-dir, else the runs/<data> folder), mark its cell ("gap"
// column; "— (cause)" in results.md). A missing report without one is a
// failure, listed at the top of results.md. --gaps: exit 0 when every report
// exists, 3 when the missing ones are all gaps, 1 when one is a failure (the
// outputs are written in every case).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "semloc/error.hpp"
#include "semloc/files.hpp"
#include "semloc/grid_report.hpp"
#include "semloc/stage.hpp"

namespace {

using semloc::Error;

std::vector<std::string> readList(const std::string& path) {
  std::vector<std::string> out;
  std::istringstream in(semloc::readFile(path));
  std::string line;
  while (std::getline(in, line)) {
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    const auto e = line.find_last_not_of(" \t\r");
    out.push_back(line.substr(b, e - b + 1));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  semloc::StageCli cli("grid-report",
                       "Collect score reports (report.json with a \"run\" object) into "
                       "results.csv, results.md, fig5.svg and index.html");
  std::string out_dir, list, title = "Semantic localization: accuracy against dictionary size";
  std::vector<std::string> reports;
  cli.app().add_option("--out-dir", out_dir, "folder for results.csv, results.md, fig5.svg, index.html")->required();
  cli.app().add_option("--reports-from", list,
                       "text file with one report.json path per line (blank lines and # comments skipped)");
  cli.app().add_option("--title", title, "title of results.md and fig5.svg")->capture_default_str();
  cli.app().add_option("reports", reports, "report.json files written by score");
  bool missing_ok = false, gaps_mode = false;
  std::string runs_dir;
  cli.app().add_flag("--missing-ok", missing_ok,
                     "a report file that does not exist is a gap (when a .gap file gives its cause) or a run "
                     "not computed, instead of an error");
  cli.app().add_flag("--gaps", gaps_mode,
                     "as --missing-ok, and exit 3 when every missing report is a gap, 1 when one is not "
                     "(0: none missing)");
  cli.app().add_option("--runs-dir", runs_dir,
                       "the run folder (runs/<data>): how far up from a missing report to look for .gap files "
                       "(default: up to the folder in runs/)");
  bool only_gaps = false;
  const int rc = cli.run(argc, argv, [&] {
    if (gaps_mode) missing_ok = true;
    std::vector<std::string> files = reports;
    if (!list.empty()) {
      const auto more = readList(list);
      files.insert(files.end(), more.begin(), more.end());
    }
    if (files.empty()) throw Error("grid-report: no report files (give paths or --reports-from)");
    const semloc::Grid g = semloc::collectGrid(files, missing_ok, runs_dir);
    semloc::writeGrid(out_dir, g, title);
    const std::filesystem::path d(out_dir);
    const bool encodings = std::filesystem::exists(d / "fig5-encodings.svg");
    cli.report("wrote " + (d / "results.md").string() + ", " + (d / "fig5.svg").string() + ", " +
               (encodings ? (d / "fig5-encodings.svg").string() + ", " : std::string()) +
               (d / "index.html").string() + ", " + (d / "results.csv").string() + " from " + std::to_string(g.runs.size()) + " reports" +
               (g.gaps.empty() ? "" : ", " + std::to_string(g.gaps.size()) + " gaps") +
               (g.missing.empty() ? "" : ", " + std::to_string(g.missing.size()) + " runs not computed"));
    for (const auto& e : g.gaps) std::cout << "grid-report: gap: " << e.file << ": " << *e.gap << "\n";
    if (!g.missing.empty()) {
      std::cerr << "grid-report: " << g.missing.size() << " runs failed without a .gap file giving the cause:\n";
      for (const auto& m : g.missing) std::cerr << "  " << m << "\n";
    }
    if (gaps_mode && !g.missing.empty()) throw Error(std::to_string(g.missing.size()) +
                                                     " runs failed (not gaps)");
    only_gaps = gaps_mode && !g.gaps.empty();
  });
  return rc == 0 && only_gaps ? 3 : rc;
}
