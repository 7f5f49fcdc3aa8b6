#pragma once
// The score report's two pictures beside the confusion matrix, as
// deterministic SVG bytes (semloc/svgplot.hpp):
//
// timeline.svg - the test walk as a strip chart: x = frame index (or seconds
//   since the first frame, when every frame has a timestamp and they never
//   decrease), rows: the true class, the classifier's class, its errors, and
//   with the unsmoothed predictions (score --raw-predictions) the smoothed
//   class and its errors. One rect per run of equal values (run-length
//   encoded), one colour per class (paletteColour(class index)) with a legend,
//   a dashed line at every change of the true class (a room change).
//   Each row is a group <g id="truth|classifier|classifier-errors|smoothed|
//   smoothed-errors">, each rect carries data-frames="b:e" (frames [b, e)).
//
// words.svg - the words per room: the mean training histogram of each class
//   (classes x dimensions heat map, each dimension scaled over the classes so
//   that its highest class mean is 1; dimensions with negative class means:
//   (mean - min) / (max - min)), with the one-way ANOVA F statistic of each
//   dimension over the training frames (as sklearn.feature_selection.f_classif)
//   drawn under it. All dimensions when there are at most kWordsDrawnAll,
//   else the kWordsDrawn most separating (the title says so). Columns are
//   grouped by the class of their highest mean, most separating first.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "semloc/matrix.hpp"
#include "semloc/schema.hpp"

namespace semloc {

// ------------------------------------------------------------------ timeline

/// Frames [begin, end) all with `value`.
struct Segment {
  std::size_t begin = 0, end = 0;
  std::int32_t value = 0;
  bool operator==(const Segment& o) const { return begin == o.begin && end == o.end && value == o.value; }
};

/// One segment per maximal run of equal values, in order (empty for empty v).
std::vector<Segment> runLengths(const std::vector<std::int32_t>& v);
/// The maximal runs of frames where truth[i] != predicted[i] (value 1), in
/// order. Throws semloc::Error when the sizes differ.
std::vector<Segment> errorRuns(const std::vector<std::int32_t>& truth, const std::vector<std::int32_t>& predicted);

struct TimelineInput {
  std::string title;
  ClassList classes;
  FrameTable frames;                    // the truth (label), timestamps
  std::vector<std::int32_t> predicted;  // the scored predictions, N
  /// The classifier's predictions before smoothing (N): with them, the
  /// predicted row is the smoothed one and the classifier row shows these.
  std::optional<std::vector<std::int32_t>> raw;
  std::string smoothing;  // the smoothed row's label detail, e.g. "hmm"
};

/// "time" when every frame has a finite timestamp, they never decrease and
/// the last is after the first; "frame" otherwise.
std::string timelineAxis(const FrameTable& frames);
/// timeline.svg. Throws semloc::Error when the sizes disagree or a label is
/// outside [0, classes).
std::string timelineSvg(const TimelineInput& t);

// ------------------------------------------------------------------ words

inline constexpr std::size_t kWordsDrawnAll = 256;  // at most this many dimensions: all drawn
inline constexpr std::size_t kWordsDrawn = 64;      // more: the 64 most separating
inline constexpr std::size_t kWordsListed = 10;     // the top words in report.md / report.json

/// Per-class means and the one-way ANOVA F of every dimension over labelled
/// frames (label -1 is skipped). With G classes that have frames and n
/// frames: F = (SSB / (G - 1)) / (SSW / (n - G)), SSB = sum_c n_c (mean_c -
/// mean)^2, SSW = sum over frames of (x - mean_class)^2; F is NaN when it is
/// undefined (G < 2, n <= G, or SSB = SSW = 0: a constant dimension), +inf
/// when SSW = 0 < SSB. Accumulated in double in frame order (Welford), so the
/// same frames give the same bytes.
struct WordStats {
  std::size_t classes = 0, dims = 0, frames = 0;
  std::vector<std::size_t> class_frames;  // C
  std::vector<double> mean;               // C x dims, row-major (0 for a class with no frames)
  std::vector<double> f;                  // dims
  /// Dimensions by F, highest first; NaN last; ties by lower index.
  std::vector<std::size_t> ranking;
  /// Dimensions are dictionary words (bow/soft without a pyramid), else "dimension".
  bool words = true;
  std::string encoding;
  /// The class with the highest mean of dimension d (lowest index on ties).
  std::size_t topClass(std::size_t d) const;
  /// The heat map's value of (class c, dimension d) in [0, 1]: mean / the
  /// highest class mean when no class mean is negative (NaN when all are 0),
  /// else (mean - min) / (max - min) (NaN when max = min); NaN when class c
  /// has no frames. Classes without frames take no part in max and min.
  double scaled(std::size_t c, std::size_t d) const;
  /// Some dimension has a negative class mean (scaled by min-max).
  bool signedValues() const;
};

/// Streaming accumulation, one frame at a time.
class WordStatsBuilder {
 public:
  WordStatsBuilder(std::size_t classes, std::size_t dims);
  /// Throws semloc::Error for a label >= classes (label < 0 is skipped).
  void add(const float* row, std::int32_t label);
  WordStats finish() const;

 private:
  std::size_t classes_, dims_;
  std::vector<std::size_t> n_;
  std::vector<double> mean_, m2_;
};

WordStats wordStats(const Matrix& h, const std::vector<std::int32_t>& labels, std::size_t classes);
/// Of a histograms artifact, read block by block. Refused naming `path` when
/// its classes are not `classes` (same codes in the same order) or it has no
/// labelled frame.
WordStats wordStatsOfFile(const std::string& path, const ClassList& classes);

/// The dimensions words.svg draws, in its column order.
std::vector<std::size_t> wordsDrawn(const WordStats& s);
/// words.svg.
std::string wordsSvg(const WordStats& s, const ClassList& classes, const std::string& title);

}  // namespace semloc
