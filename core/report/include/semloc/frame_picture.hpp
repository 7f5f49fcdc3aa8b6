#pragma once
// One frame, drawn (show): the colour image rebuilt from the cloud, its
// keypoints coloured by the word their descriptor was assigned (dropped ones
// marked apart), the per-class scores as bars (the predicted class
// highlighted, the true one marked) and a caption; written as a PNG by Cairo.
// The same keypoints as a binary PLY coloured by word (pcl::PLYWriter).
// Both are deterministic bytes (nothing depends on the time or the thread
// count) and written atomically.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace semloc {

using Rgb = std::array<std::uint8_t, 3>;

/// A keypoint as drawn: its pixel in the frame's image (u right, v down; may
/// be fractional when projected), its word (-1: none, i.e. dropped or no
/// dictionary), whether describe gave it a descriptor, its detector response.
struct PictureKeypoint {
  double u = 0, v = 0;
  std::int32_t word = -1;
  bool described = false;
  float response = 0;
};

struct FramePicture {
  int width = 0, height = 0;          // the frame's image, pixels
  std::vector<std::uint8_t> rgb;      // width*height*3, row-major
  std::vector<std::uint8_t> valid;    // width*height: 0 where the cloud has no finite point
  std::vector<PictureKeypoint> keypoints;
  std::uint32_t k = 0;                // dictionary size (0: no dictionary, keypoints coloured by response)
  std::vector<std::string> class_codes, class_names;  // bars, in class index order
  std::vector<float> scores;          // empty: no bars
  std::string scores_title;           // e.g. "scores (probability)", "smoothed scores (hmm)"
  std::int32_t truth = -1, predicted = -1;
  std::vector<std::string> caption;   // lines under the image
};

/// Where things are in the PNG of a FramePicture (what the tests read back).
struct FrameLayout {
  int width = 0, height = 0;          // of the PNG
  int image_x = 0, image_y = 0, scale = 1;  // frame pixel (u, v) covers [image_x + u*scale, +scale) x [image_y + v*scale, +scale)
  int bar_x = 0, bar_len = 0, bar_h = 0;    // a bar starts at bar_x; bar_len is a full-scale bar
  std::vector<int> bar_y;             // top of class c's bar
  double bar_full = 1;                // the score of a full-scale bar (1 for scores in [0, 1], else max |score|)
  int truth_x = 0;                    // the true class's marker: a black triangle left of the bar, its centre
  int legend_x = 0, legend_y = 0;     // the word legend's first swatch
  int marker_radius = 4;              // a described keypoint's disk, a dropped one's cross (outlined in black from 3):
                                      // this far from its centre: 2 to 4 px, smaller for dense keypoints
  /// The PNG pixel at the centre of a keypoint's mark (described: its disk; dropped: its cross).
  std::pair<int, int> centre(double u, double v) const;
};

/// The deterministic colour of word w of a K-word dictionary (hues by the
/// golden ratio, three saturations: neighbours differ for any K).
Rgb wordColour(std::uint32_t w);
/// A frame pixel with no finite point.
inline constexpr Rgb kInvalidColour{192, 192, 192};
/// The fill of the predicted class's bar and of the other bars.
inline constexpr Rgb kPredictedBar{0, 114, 178}, kOtherBar{150, 150, 150};
/// A dropped keypoint in the PLY.
inline constexpr Rgb kDroppedPly{128, 128, 128};
/// Keypoints without a dictionary: response from low to high.
Rgb responseColour(double t);

FrameLayout frameLayout(const FramePicture& p);

/// Draws the picture and writes it as a PNG at `path` (atomically). Throws
/// semloc::Error naming `path` when the sizes disagree or Cairo fails.
void writeFramePng(const std::string& path, const FramePicture& p);

/// A binary PLY of points (xyz: 3 floats each) with their colours and, when
/// `words` is not empty, an int32 property "word" per point. Atomic; errors
/// name `path`.
void writeKeypointsPly(const std::string& path, const std::vector<float>& xyz, const std::vector<Rgb>& colours,
                       const std::vector<std::int32_t>& words);

}  // namespace semloc
