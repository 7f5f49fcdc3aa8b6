#pragma once
// show: one frame drawn (semloc/frame_picture.hpp) from a run's artifacts or
// live through the Localizer, as <stem>.png and <stem>.ply.
#include <string>
#include <vector>

#include "semloc/frame_picture.hpp"
#include "semloc/localize.hpp"

namespace semloc {

/// A frame of a run: the manifest's frame (its cloud read with loadFrame and
/// the manifest's camera), its keypoints and descriptors, optionally the
/// dictionary (words) and the predictions (bars: the classifier's or, from
/// smooth, the smoothed ones).
struct ShowRunInputs {
  std::string manifest, sequence, frame, keypoints, descriptors, dictionary, predictions;
};

/// What show writes: the picture, and the keypoints for the PLY.
struct FrameShow {
  FramePicture picture;
  std::vector<float> xyz;          // 3 per keypoint
  std::vector<Rgb> colours;        // per keypoint: its word's (dropped: kDroppedPly; no dictionary: by response)
  std::vector<std::int32_t> words; // per keypoint: its word, -1 when dropped; empty without a dictionary
  std::string stem;                // file name of the outputs without extension
  Json summary;                    // the line show prints
};

/// Reads and checks everything first: the frame id in the sequence, the
/// keypoints and descriptors of that sequence (same frames, the descriptors
/// made at these keypoints: detector, its parameters, counts), the dictionary
/// of the descriptors' feature and recipe, the predictions of the same frames
/// and classes. An unorganized cloud is projected with the manifest's camera
/// when the manifest gives one, else refused. Errors name the file.
FrameShow showFromRun(const ShowRunInputs& in);

/// A live frame: the Localizer's answer with its detail (localize(path,
/// true)); the bars are its scores (smoothed when it has a smoother), no true
/// class. A global model's frame has no keypoints. Unorganized clouds are
/// projected with the model recipe's camera.
FrameShow showLive(const Localization& l, const TrainedRun& run);

/// Writes out_dir/<stem>.ply then out_dir/<stem>.png (each atomically);
/// returns their paths and adds them to the summary.
std::vector<std::string> writeFrameShow(FrameShow& s, const std::string& out_dir);

/// A frame id or file name made a file name: [A-Za-z0-9._-] kept, others '_'.
std::string showStem(const std::string& id);

}  // namespace semloc
