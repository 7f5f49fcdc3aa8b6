// grid-report: the whole detector x feature x K x classifier grid in one place.
//
//   grid-report --out-dir DIR [--reports-from LIST] [--title T] [--missing-ok | --gaps]
//               [--runs-dir RUNS] report.json...
//
// Reads score's report.json files (each must carry "run": {detector, feature,
// k, classifier}) and writes
//   DIR/results.csv  detector,feature,k,classifier,global,smooth,accuracy,balanced_accuracy,macro_f1,n_frames,
//                    cv_accuracy,cv_split,report,gap (one row per report)
//   DIR/results.md   the table of the unsmoothed runs, with one more column group per
//                    smoothing method (run.smooth: hmm, window) and the CV accuracy of the
//                    model's parameter search; then smoothing gains, CV vs test, SVM vs kNN
//   DIR/fig5.svg     accuracy against K, one line per feature, one panel per
//                    detector (rows) x classifier (columns: svm, knn, others);
//                    global descriptors (k = 0 or feature "esf") as dashed
//                    horizontal lines in every panel of their classifier.
// Rows are sorted (detector, feature, k, classifier with svm before knn), so the
// output does not depend on the order of the inputs. results.csv, the file Make
// tracks, is written last.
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
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/params.hpp"
#include "semloc/stage.hpp"
#include "semloc/svgplot.hpp"

namespace {

using semloc::Error;
using semloc::Json;
using semloc::fail;

struct Entry {
  std::string file, detector, feature, classifier;
  long long k = 0;
  bool global = false;
  double accuracy = 0.0;
  std::optional<double> balanced, macro_f1;
  long long n_frames = 0;
  std::string smooth = "none";      // run.smooth: the temporal smoothing of the predictions
  std::optional<double> cv_accuracy;  // the model's cross-validated accuracy (svm's C/gamma search)
  std::string cv_split;             // its folds: "blocks" | "random" ("" when unknown)
  // smoothed runs: balanced accuracy of the training walk's out-of-fold
  // predictions, unsmoothed and smoothed (report.json "smoothing")
  std::optional<double> cv_raw_balanced, cv_smooth_balanced;
  std::optional<std::string> gap;  // a cell that could not be computed, and why
};

int classifierRank(const std::string& c) {
  if (c == "svm") return 0;
  if (c == "knn") return 1;
  return 2;
}

bool classifierLess(const std::string& a, const std::string& b) {
  const int ra = classifierRank(a), rb = classifierRank(b);
  return ra != rb ? ra < rb : a < b;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string classifierTitle(const std::string& c) {
  if (c == "svm") return "SVM classifier";
  if (c == "knn") return "k-NN classifier";
  return c + " classifier";
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::optional<double> optNumber(const Json& j, const char* key, const std::string& file) {
  if (!j.contains(key) || j.at(key).is_null()) return std::nullopt;
  if (!j.at(key).is_number()) fail(file, std::string("\"") + key + "\" is not a number");
  return j.at(key).get<double>();
}

Entry readEntry(const std::string& file) {
  Json j;
  try {
    j = Json::parse(readFile(file));
  } catch (const Json::exception& e) {
    fail(file, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) fail(file, "not a score report (not a JSON object)");
  if (!j.contains("run") || !j.at("run").is_object())
    fail(file, "has no \"run\" object {detector, feature, k, classifier} (pass score --run-info)");
  const Json& run = j.at("run");
  Entry e;
  e.file = file;
  auto str = [&](const char* key, bool required) -> std::string {
    if (!run.contains(key) || run.at(key).is_null()) {
      if (required) fail(file, std::string("run.") + key + " is missing");
      return "";
    }
    if (!run.at(key).is_string()) fail(file, std::string("run.") + key + " is not a string");
    return run.at(key).get<std::string>();
  };
  e.feature = str("feature", true);
  e.classifier = str("classifier", true);
  e.detector = str("detector", false);
  e.smooth = str("smooth", false);
  if (e.smooth.empty()) e.smooth = "none";
  if (run.contains("k") && !run.at("k").is_null()) {
    const Json& k = run.at("k");
    if (k.is_number_integer()) {
      e.k = k.get<long long>();
    } else if (k.is_string()) {
      try {
        std::size_t used = 0;
        e.k = std::stoll(k.get<std::string>(), &used);
        if (used != k.get<std::string>().size()) throw std::invalid_argument("trailing");
      } catch (const std::exception&) {
        fail(file, "run.k is not an integer: " + k.dump());
      }
    } else {
      fail(file, "run.k is not an integer: " + k.dump());
    }
    if (e.k < 0) fail(file, "run.k is negative");
  }
  e.global = e.k == 0 || lower(e.feature) == "esf";
  if (e.detector.empty()) {
    if (!e.global) fail(file, "run.detector is missing (only global descriptors go without one)");
    e.detector = "none";
  }
  const auto acc = optNumber(j, "accuracy", file);
  if (!acc) fail(file, "has no \"accuracy\"");
  if (*acc < 0.0 || *acc > 1.0) fail(file, "accuracy outside [0, 1]");
  e.accuracy = *acc;
  e.balanced = optNumber(j, "balanced_accuracy", file);
  e.macro_f1 = optNumber(j, "macro_f1", file);
  if (j.contains("n_frames") && j.at("n_frames").is_number_integer())
    e.n_frames = j.at("n_frames").get<long long>();
  if (j.contains("smoothing") && j["smoothing"].is_object()) {
    const Json& sm = j["smoothing"];
    if (sm.contains("cv_raw_balanced_accuracy") && sm["cv_raw_balanced_accuracy"].is_number())
      e.cv_raw_balanced = sm["cv_raw_balanced_accuracy"].get<double>();
    if (sm.contains("cv_balanced_accuracy") && sm["cv_balanced_accuracy"].is_number())
      e.cv_smooth_balanced = sm["cv_balanced_accuracy"].get<double>();
  }
  // classify records the model's fit_info in the predictions' provenance, which
  // score copies (smooth records its own parameters: no CV figure there)
  if (j.contains("provenance") && j["provenance"].is_object()) {
    const Json& pp = j["provenance"].value("params", Json::object());
    if (pp.is_object() && pp.contains("fit_info") && pp["fit_info"].is_object()) {
      const Json& fi = pp["fit_info"];
      if (fi.contains("cv_accuracy") && fi["cv_accuracy"].is_number()) e.cv_accuracy = fi["cv_accuracy"].get<double>();
      if (fi.contains("cv") && fi["cv"].is_object() && fi["cv"].contains("split") && fi["cv"]["split"].is_string())
        e.cv_split = fi["cv"]["split"].get<std::string>();
      else if (e.cv_accuracy)
        e.cv_split = "random";  // before contiguous blocks existed, the folds were random
    }
  }
  return e;
}


namespace fs = std::filesystem;

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

/// The causes in the *.gap files directly in the ancestor folders of a missing
/// report, from the run folder down (upstream stages first), "; "-joined;
/// nullopt when there is none. The walk stops at runs_dir when it is an
/// ancestor, else at the folder whose parent is named "runs"; with neither,
/// only the report's own folder is searched.
std::optional<std::string> gapCause(const std::string& report, const std::string& runs_dir) {
  fs::path stop = runs_dir.empty() ? fs::path() : fs::absolute(runs_dir).lexically_normal();
  if (!stop.empty() && stop.filename().empty()) stop = stop.parent_path();  // a trailing slash
  std::vector<fs::path> folders;
  fs::path d = fs::absolute(report).lexically_normal().parent_path();
  bool stop_is_ancestor = false;
  if (!stop.empty())
    for (fs::path p = d;; p = p.parent_path()) {
      if (p == stop) { stop_is_ancestor = true; break; }
      if (p == p.parent_path()) break;
    }
  // no run folder above the report: its own folder only
  bool in_runs = stop_is_ancestor;
  for (fs::path p = d; !in_runs && p != p.parent_path(); p = p.parent_path())
    in_runs = p.parent_path().filename() == "runs";
  for (;; d = d.parent_path()) {
    folders.push_back(d);
    if (!in_runs || (stop_is_ancestor ? d == stop : d.parent_path().filename() == "runs")) break;
    if (d == d.parent_path()) break;
  }
  std::vector<std::string> causes;
  for (auto it = folders.rbegin(); it != folders.rend(); ++it) {
    std::error_code ec;
    std::vector<fs::path> gaps;
    for (const auto& e : fs::directory_iterator(*it, ec))
      if (e.path().extension() == ".gap" && e.is_regular_file(ec)) gaps.push_back(e.path());
    std::sort(gaps.begin(), gaps.end());
    for (const auto& g : gaps) {
      std::ifstream in(g);
      std::string line;
      std::getline(in, line);
      line = trimmed(line);
      causes.push_back(line.empty() ? g.filename().string() + " (no cause given)" : line);
    }
  }
  if (causes.empty()) return std::nullopt;
  std::string out;
  for (const auto& c : causes) out += (out.empty() ? "" : "; ") + c;
  return out;
}

/// The run of a report Makefile.pipeline did not manage to write, from its path
/// (docs/pipeline.md): <det>/<feat>/dict-<train>-k<K>/<cls>/report-<test>/report.json
/// or global/<feat>/fit-<train>/<cls>/report-<test>/report.json, with
/// smooth-<method>/ before report-<test>/ for smoothed runs.
Entry entryFromPath(const std::string& file) {
  Entry e;
  e.file = file;
  std::vector<std::string> parts;
  for (const auto& p : fs::path(file).lexically_normal()) parts.push_back(p.string());
  std::string smooth = "none";
  if (parts.size() >= 3 && parts[parts.size() - 3].rfind("smooth-", 0) == 0) {
    smooth = parts[parts.size() - 3].substr(7);
    parts.erase(parts.end() - 3);
  }
  e.smooth = smooth;
  const std::size_t n = parts.size();
  if (n >= 6 && parts[n - 2].rfind("report-", 0) == 0) {
    e.classifier = parts[n - 3];
    const std::string& fit = parts[n - 4];
    e.feature = parts[n - 5];
    const auto kpos = fit.rfind("-k");
    if (fit.rfind("fit-", 0) == 0 && parts[n - 6] == "global") {
      e.global = true;
      e.detector = "none";
      return e;
    }
    if (fit.rfind("dict-", 0) == 0 && kpos != std::string::npos) {
      try {
        e.k = std::stoll(fit.substr(kpos + 2));
        e.detector = parts[n - 6];
        e.global = lower(e.feature) == "esf";
        return e;
      } catch (const std::exception&) {
      }
    }
  }
  e = Entry{};  // not a pipeline path: the file names the cell
  e.file = file;
  e.detector = "?";
  e.feature = file;
  return e;
}

bool entryLess(const Entry& a, const Entry& b) {
  if (a.global != b.global) return !a.global;  // local results first
  if (a.detector != b.detector) return a.detector < b.detector;
  if (a.feature != b.feature) return a.feature < b.feature;
  if (a.k != b.k) return a.k < b.k;
  if (a.classifier != b.classifier) return classifierLess(a.classifier, b.classifier);
  return a.smooth != b.smooth && (a.smooth == "none" || (b.smooth != "none" && a.smooth < b.smooth));
}

/// The cell of a run whatever its smoothing.
using CellKey = std::tuple<bool, std::string, std::string, long long, std::string>;
CellKey cellKey(const Entry& e) { return {e.global, e.detector, e.feature, e.k, e.classifier}; }

std::string fixed(double v, int d = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", d, v);
  return buf;
}

const char* kDash = "\xE2\x80\x93";    // "–"
const char* kEmDash = "\xE2\x80\x94";  // "—"

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string mdCell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string kText(const Entry& e) { return e.global ? "global" : std::to_string(e.k); }

std::string resultsCsv(const std::vector<Entry>& es) {
  std::string s =
      "detector,feature,k,classifier,global,smooth,accuracy,balanced_accuracy,macro_f1,n_frames,cv_accuracy,"
      "cv_split,report,gap\n";
  for (const auto& e : es) {
    s += csvField(e.detector) + "," + csvField(e.feature) + "," + std::to_string(e.k) + "," +
         csvField(e.classifier) + "," + (e.global ? "1" : "0") + "," + csvField(e.smooth) + ",";
    if (e.gap)
      s += ",,,,,," + csvField(e.file) + "," + csvField(*e.gap) + "\n";
    else
      s += fixed(e.accuracy, 6) + "," + (e.balanced ? fixed(*e.balanced, 6) : "") + "," +
           (e.macro_f1 ? fixed(*e.macro_f1, 6) : "") + "," + std::to_string(e.n_frames) + "," +
           (e.cv_accuracy ? fixed(*e.cv_accuracy, 6) : "") + "," + csvField(e.cv_split) + "," + csvField(e.file) +
           ",\n";
  }
  return s;
}

std::string resultsMd(const std::vector<Entry>& cells, const std::vector<Entry>& es, const std::string& title,
                      const std::vector<std::string>& missing, const std::vector<Entry>& smoothed) {
  // the smoothed runs, by cell and method
  std::set<std::string> method_set;
  std::map<CellKey, std::map<std::string, const Entry*>> sm;
  for (const auto& e : smoothed) {
    method_set.insert(e.smooth);
    sm[cellKey(e)][e.smooth] = &e;
  }
  const std::vector<std::string> methods(method_set.begin(), method_set.end());
  bool any_cv = false;
  for (const auto& e : es) any_cv = any_cv || e.cv_accuracy.has_value();
  const std::size_t gaps = cells.size() - es.size();
  std::string s = "# " + mdCell(title) + "\n\n" + std::to_string(es.size()) + " runs" +
                  (gaps ? ", " + std::to_string(gaps) + " gaps (runs the data cannot support; the cause is in the table)"
                        : std::string()) +
                  ". K = dictionary size (\"global\": a global descriptor, no dictionary).\n\n";
  if (!missing.empty()) {
    s += "**" + std::to_string(missing.size()) +
         " runs could not be computed** (their stage failed without leaving a .gap file with the cause; the "
         "make log says why):\n\n";
    for (const auto& m : missing) s += "- `" + m + "`\n";
    s += "\n";
  }
  s += "| Detector | Feature | K | Classifier | Accuracy | Balanced accuracy |";
  std::string rule = "|---|---|---:|---|---:|---:|";
  for (const auto& m : methods) {
    s += " Accuracy (" + mdCell(m) + ") | Balanced (" + mdCell(m) + ") |";
    rule += "---:|---:|";
  }
  if (any_cv) {
    s += " CV accuracy | CV folds |";
    rule += "---:|---|";
  }
  s += "\n" + rule + "\n";
  for (const auto& e : cells) {
    s += "| " + mdCell(e.detector) + " | " + mdCell(e.feature) + " | " + kText(e) + " | " +
         mdCell(e.classifier) + " | " +
         (e.gap ? std::string(kEmDash) + " (" + mdCell(*e.gap) + ")" : fixed(e.accuracy)) + " | " +
         (e.balanced && !e.gap ? fixed(*e.balanced) : kDash) + " |";
    for (const auto& m : methods) {
      const Entry* x = nullptr;
      if (auto it = sm.find(cellKey(e)); it != sm.end())
        if (auto jt = it->second.find(m); jt != it->second.end()) x = jt->second;
      s += " " + (x ? fixed(x->accuracy) : std::string(kDash)) + " | " +
           (x && x->balanced ? fixed(*x->balanced) : std::string(kDash)) + " |";
    }
    if (any_cv)
      s += " " + (e.cv_accuracy && !e.gap ? fixed(*e.cv_accuracy) : std::string(kDash)) + " | " +
           (e.cv_split.empty() ? std::string(kDash) : mdCell(e.cv_split)) + " |";
    s += "\n";
  }

  // what smoothing changes, per method, over the cells that have both
  for (const auto& m : methods) {
    int n = 0, up = 0, down = 0, bup = 0, bdown = 0, ncv = 0;
    double da = 0, db = 0, cv_gain = 0, cv_test_gap = 0;
    int nb = 0;
    for (const auto& e : es) {
      auto it = sm.find(cellKey(e));
      if (it == sm.end() || !it->second.count(m)) continue;
      const Entry& x = *it->second.at(m);
      ++n;
      da += x.accuracy - e.accuracy;
      up += x.accuracy > e.accuracy;
      down += x.accuracy < e.accuracy;
      if (x.balanced && e.balanced) {
        db += *x.balanced - *e.balanced;
        bup += *x.balanced > *e.balanced;
        bdown += *x.balanced < *e.balanced;
        ++nb;
        if (x.cv_raw_balanced && x.cv_smooth_balanced) {
          ++ncv;
          cv_gain += *x.cv_smooth_balanced - *x.cv_raw_balanced;
          cv_test_gap += *x.cv_smooth_balanced - *x.balanced;
        }
      }
    }
    if (n == 0) continue;
    s += "\nSmoothing " + m + ": accuracy up in " + std::to_string(up) + ", down in " + std::to_string(down) + " of " +
         std::to_string(n) + " runs; mean change " + (da >= 0 ? "+" : "") + fixed(da / n) + " accuracy" +
         (nb ? std::string(", ") + (db >= 0 ? "+" : "") + fixed(db / nb) + " balanced accuracy (up in " +
                   std::to_string(bup) + ", down in " + std::to_string(bdown) + ")"
             : std::string()) +
         ".\n";
    if (ncv)
      s += "Smoothing " + m + " on the training walk (block CV, " + std::to_string(ncv) +
           " runs): mean change " + (cv_gain >= 0 ? "+" : "") + fixed(cv_gain / ncv) +
           " balanced accuracy out of fold; mean CV - test gap of the smoothed balanced accuracy " +
           fixed(cv_test_gap / ncv) + ".\n";
  }
  // cross-validated accuracy of the training sequence against the test sequence
  if (any_cv) {
    std::map<std::string, std::pair<int, double>> gap;  // split -> (runs, sum of cv - test)
    std::map<std::string, double> cv_sum, test_sum;
    for (const auto& e : es)
      if (e.cv_accuracy) {
        const std::string sp = e.cv_split.empty() ? "unknown" : e.cv_split;
        ++gap[sp].first;
        gap[sp].second += *e.cv_accuracy - e.accuracy;
        cv_sum[sp] += *e.cv_accuracy;
        test_sum[sp] += e.accuracy;
      }
    for (const auto& [sp, g] : gap)
      s += "\nCV vs test (" + sp + " folds, " + std::to_string(g.first) + " runs): mean CV accuracy " +
           fixed(cv_sum[sp] / g.first) + ", mean test accuracy " + fixed(test_sum[sp] / g.first) +
           ", mean gap " + fixed(g.second / g.first) + ".\n";
  }

  const auto best = std::max_element(es.begin(), es.end(), [](const Entry& a, const Entry& b) {
    return a.accuracy < b.accuracy;
  });
  s += "\nBest accuracy: " + fixed(best->accuracy) + " (" + best->detector + ", " + best->feature +
       ", K = " + kText(*best) + ", " + best->classifier + ")\n";

  // SVM vs kNN per (detector, feature, K)
  struct Pair { std::optional<double> svm, knn; bool global = false; };
  std::map<std::tuple<bool, std::string, std::string, long long>, Pair> pairs;
  for (const auto& e : es) {
    if (e.classifier != "svm" && e.classifier != "knn") continue;
    auto& p = pairs[{e.global, e.detector, e.feature, e.k}];
    p.global = e.global;
    (e.classifier == "svm" ? p.svm : p.knn) = e.accuracy;
  }
  s += "\n## SVM vs kNN\n\n";
  if (pairs.empty()) {
    s += "No svm or knn results.\n";
    return s;
  }
  s += "| Detector | Feature | K | SVM accuracy | kNN accuracy | SVM - kNN | SVM >= kNN |\n"
       "|---|---|---:|---:|---:|---:|---|\n";
  int both = 0, svm_wins = 0;
  for (const auto& [key, p] : pairs) {
    const auto& [global, det, feat, k] = key;
    s += "| " + mdCell(det) + " | " + mdCell(feat) + " | " + (global ? "global" : std::to_string(k)) +
         " | " + (p.svm ? fixed(*p.svm) : kDash) + " | " + (p.knn ? fixed(*p.knn) : kDash) + " | ";
    if (p.svm && p.knn) {
      ++both;
      const bool yes = *p.svm >= *p.knn;
      svm_wins += yes;
      s += fixed(*p.svm - *p.knn) + " | " + (yes ? "yes" : "no") + " |\n";
    } else {
      s += std::string(kDash) + " | " + kDash + " (" + (p.svm ? "no knn run" : "no svm run") + ") |\n";
    }
  }
  s += "\nSVM >= kNN in " + std::to_string(svm_wins) + " of " + std::to_string(both) +
       " configurations that have both classifiers.\n";
  return s;
}

// ------------------------------------------------------------------ figure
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
  const std::size_t per_line = std::max<std::size_t>(1, static_cast<std::size_t>((width - 40) / 170));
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
    const double lx = ox + 14 + 170.0 * static_cast<double>(i % per_line);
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

std::vector<std::string> readList(const std::string& path) {
  std::vector<std::string> out;
  std::istringstream in(readFile(path));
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
                       "results.csv, results.md and fig5.svg");
  std::string out_dir, list, title = "Semantic localization: accuracy against dictionary size";
  std::vector<std::string> reports;
  cli.app().add_option("--out-dir", out_dir, "folder for results.csv, results.md, fig5.svg")->required();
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
    std::vector<Entry> es, gaps, smoothed;
    std::vector<std::string> missing;
    for (const auto& f : files) {
      if (missing_ok && !std::filesystem::exists(f)) {
        if (auto cause = gapCause(f, runs_dir)) {
          Entry g = entryFromPath(f);
          g.gap = *cause;
          gaps.push_back(std::move(g));
        } else {
          missing.push_back(f);
        }
      } else {
        es.push_back(readEntry(f));
      }
    }
    // the smoothed runs are column groups of their cell, not cells
    for (auto* v : {&es, &gaps}) {
      auto mid = std::stable_partition(v->begin(), v->end(), [](const Entry& e) { return e.smooth == "none"; });
      for (auto it = mid; it != v->end(); ++it)
        if (!it->gap) smoothed.push_back(*it);
      v->erase(mid, v->end());
    }
    std::sort(smoothed.begin(), smoothed.end(), entryLess);
    for (std::size_t i = 1; i < smoothed.size(); ++i)
      if (cellKey(smoothed[i - 1]) == cellKey(smoothed[i]) && smoothed[i - 1].smooth == smoothed[i].smooth)
        fail(smoothed[i].file, "same run (smoothing " + smoothed[i].smooth + ") as " + smoothed[i - 1].file);
    if (es.empty()) throw Error("grid-report: none of the " + std::to_string(files.size()) + " unsmoothed reports exists");
    std::vector<Entry> cells = es;
    cells.insert(cells.end(), gaps.begin(), gaps.end());
    std::sort(es.begin(), es.end(), entryLess);
    std::sort(cells.begin(), cells.end(), entryLess);
    for (std::size_t i = 1; i < cells.size(); ++i) {
      const Entry &a = cells[i - 1], &b = cells[i];
      if (a.global == b.global && a.detector == b.detector && a.feature == b.feature && a.k == b.k &&
          a.classifier == b.classifier)
        fail(b.file, "same run (" + b.detector + ", " + b.feature + ", k = " + std::to_string(b.k) +
                         ", " + b.classifier + ") as " + a.file);
    }
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) fail(out_dir, "cannot create the output folder: " + ec.message());
    const std::filesystem::path d(out_dir);
    // results.csv is Make's target: last, so that an interruption never leaves
    // it newer than a missing results.md or fig5.svg
    semloc::writeFileAtomic((d / "results.md").string(), resultsMd(cells, es, title, missing, smoothed));
    semloc::writeFileAtomic((d / "fig5.svg").string(), fig5(es, title));
    std::vector<Entry> rows = cells;
    rows.insert(rows.end(), smoothed.begin(), smoothed.end());
    std::sort(rows.begin(), rows.end(), entryLess);
    semloc::writeFileAtomic((d / "results.csv").string(), resultsCsv(rows));
    cli.report("wrote " + (d / "results.md").string() + ", " + (d / "fig5.svg").string() + ", " +
               (d / "results.csv").string() + " from " + std::to_string(es.size()) + " reports" +
               (gaps.empty() ? "" : ", " + std::to_string(gaps.size()) + " gaps") +
               (missing.empty() ? "" : ", " + std::to_string(missing.size()) + " runs not computed"));
    for (const auto& g : gaps) std::cout << "grid-report: gap: " << g.file << ": " << *g.gap << "\n";
    if (!missing.empty()) {
      std::cerr << "grid-report: " << missing.size() << " runs failed without a .gap file giving the cause:\n";
      for (const auto& m : missing) std::cerr << "  " << m << "\n";
    }
    if (gaps_mode && !missing.empty()) throw Error(std::to_string(missing.size()) +
                                                   " runs failed (not gaps)");
    only_gaps = gaps_mode && !gaps.empty();
  });
  return rc == 0 && only_gaps ? 3 : rc;
}
