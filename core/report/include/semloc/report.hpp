#pragma once
// The score report: metrics of one predictions artifact as JSON (machine),
// Markdown (person) and a confusion-matrix SVG. Definitions of every number
// are in semloc/metrics.hpp and repeated in the JSON ("definitions").
//
// report.json (format "semloc_report" = kReportFormat):
//   title, run (object given by score --run-info, or null), n_frames, correct,
//   accuracy, balanced_accuracy, macro_precision, macro_f1,
//   classes [code...], class_names [name...],
//   per_class [{code, name, support, predicted, true_positive, precision, recall, f1}],
//   confusion [[int]] (rows = truth, cols = predicted, class index order),
//   confusion_normalized [[number|null]] (row / support; null rows: no truth frames),
//   provenance {predictions {path, xxh3_64}, stage, version, classifier, score_kind,
//               sequence, params (the artifact's semloc_params), inputs (its semloc_inputs)},
//   smoothing (null, or for smoothed predictions: smoothingSummary below),
//   definitions {name: text}
// Undefined values (see metrics.hpp) are null in JSON and "–" in Markdown.
#include <string>

#include "semloc/metrics.hpp"
#include "semloc/params.hpp"
#include "semloc/schema.hpp"

namespace semloc {

inline constexpr int kReportFormat = 1;

struct Report {
  std::string title;
  ClassList classes;
  Metrics metrics;
  Json run;          // null when not given
  Json provenance = Json::object();
};

/// Metrics of a predictions artifact. `predictions_record` is
/// inputRecord(path) of the file it was read from; `path` names the file in
/// errors (unlabeled frames, labels out of range, no frames).
Report buildReport(const PredictionArtifact& p, const std::string& path,
                   const Json& predictions_record, const std::string& title, const Json& run);

Json reportJson(const Report& r);
/// For predictions written by smooth: {method, transition_model, prior, floor,
/// window, temperature, tuned, cv_folds, cv_raw_accuracy,
/// cv_raw_balanced_accuracy, cv_accuracy, cv_balanced_accuracy} (the cv_*
/// from the block cross-validation on the training walk, when it ran) out of
/// the report's provenance; null for any other stage. reportJson's
/// "smoothing".
Json smoothingSummary(const Json& provenance);
std::string reportMarkdown(const Report& r);
std::string confusionSvg(const Report& r);

/// Writes dir/report.md, dir/confusion.svg and then dir/report.json (each
/// atomically; dir is created): report.json, the file Make tracks, comes last.
/// Returns the Markdown.
std::string writeReport(const std::string& dir, const Report& r);

}  // namespace semloc
