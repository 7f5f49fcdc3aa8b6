#pragma once
// The smooth stage's work behind its executable: a predictions artifact joined
// with the frame timestamps (a manifest's, or the ones its frames carry) and
// with the model it was made with (its class list, score kind and training
// walk, whose room changes smoothing learns), smoothed, and compared with the
// raw labels on the labelled frames.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "semloc/manifest.hpp"
#include "semloc/metrics.hpp"
#include "semloc/model.hpp"
#include "semloc/schema.hpp"
#include "semloc/smooth.hpp"

namespace semloc {

/// The order in which a sequence's frames are filtered, and where the filter restarts.
struct FrameTiming {
  std::vector<std::size_t> order;  // a permutation of the frames (the identity without timestamps)
  std::vector<bool> resets;        // smoothSequence's reset_before; empty when no restart was asked for
  std::size_t restarts = 0;        // true flags in resets
  std::string source;              // the file the timestamps come from; "" = none: the frames as listed
};

/// The frame order of predictions `p` (read from `predictions_path`): by the
/// "timestamp" of the manifest's frames of p.sequence, joined by frame id, when
/// `manifest` is given; else by the timestamps p's frames carry (an import with
/// timestamps, e.g. TUM), if any; else as listed. With reset_gap > 0 the filter
/// restarts where consecutive timestamps differ by more than reset_gap seconds.
/// Throws naming the file when the manifest has no such sequence or lacks one
/// of p's frames, when only some frames have a timestamp or one is not finite,
/// and when reset_gap > 0 has no timestamps to go by.
FrameTiming frameTiming(const PredictionArtifact& p, const std::string& predictions_path, const Manifest* manifest,
                        double reset_gap);

/// What smoothPredictions did.
struct SmoothedPredictions {
  /// The input's header (sequence, classes, frames) and classifier with the
  /// smoothed predictions; prov is left empty for the caller to fill.
  PredictionArtifact smoothed;
  SmoothChoice choice;        // chooseSmoothing's, for the model's training walk
  FrameTiming timing;
  std::size_t changed = 0;    // frames whose label smoothing changed
  /// Over the labelled frames (truth >= 0): the raw labels' metrics and the
  /// smoothed labels'; nullopt when no frame is labelled.
  std::optional<Metrics> before, after;
};

/// The smooth stage: `p` made with the model `info` (both named by their files
/// in errors), frames ordered by frameTiming (with the manifest at
/// `manifest_path`, loaded here, unless that is empty), the
/// smoothing of `method` ("hmm", "window", "none") chosen on the model's
/// training walk from `grid` (chooseSmoothing) and run over the frames in that
/// order (smoothSequence). Throws naming the file when the class lists differ,
/// hmm gets uncalibrated scores from a model that calibrates its scores,
/// chooseSmoothing fails (the model) or the filter refuses the scores (the
/// predictions).
SmoothedPredictions smoothPredictions(const PredictionArtifact& p, const std::string& predictions_path,
                                      const ModelInfo& info, const std::string& model_path,
                                      const std::string& manifest_path, const std::string& method, double reset_gap,
                                      const SmoothGrid& grid);

/// What a smoothed predictions artifact records of how it was made (its
/// provenance params): the method and what it ran with, the calibration's
/// temperature, the score kind, the tuning and the frame order.
Json smoothParams(const SmoothedPredictions& r, const PredictionArtifact& p, const ModelInfo& info,
                  const std::string& method, double reset_gap);

}  // namespace semloc
