#pragma once
// Dataset importers: a labelled RGB-D dataset in its own layout -> a semloc
// manifest (JSON, docs/manifest.md) that names the dataset's own files (no
// copies): PCD folders + CSV, ImageCLEF 2014 Robot Vision (.mat v5),
// NYU Depth v2's labelled .mat (v7.3 = HDF5), SUN RGB-D frame folders and TUM
// RGB-D sequences. Each maps the dataset's classes to manifest classes (codes)
// and keeps the dataset's names, carries timestamps and object flags where
// the dataset has them, and refuses what it cannot interpret, naming the file
// and the field. docs/datasets.md says where each dataset comes from.
// The .mat files are read with libmatio (Debian libmatio-dev).
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "semloc/manifest.hpp"
#include "semloc/params.hpp"

namespace semloc {

/// What every importer takes.
struct ImportOptions {
  std::string name = "dataset";   // the manifest's "name"
  std::string sequence;           // the sequence to write ("" = the importer's default)
  /// code,name of the manifest's classes, in order (empty: the dataset's own,
  /// or with a --merge base, the base's). A frame whose class is not among them
  /// is refused, or left out with skip_unlisted.
  std::vector<std::pair<std::string, std::string>> classes;
  bool skip_unlisted = false;
  std::string manifest_dir = ".";  // where the manifest will live: paths are written relative to it
  std::optional<Camera> camera;    // intrinsics instead of the dataset's defaults
};

/// What an importer made: the manifest and a line per fact worth reporting.
struct ImportResult {
  Json manifest;
  std::vector<std::string> notes;
};

/// Today's layout: a folder of .pcd files and a CSV "frame,label".
ImportResult importPcdFolder(const std::string& folder, const std::string& csv, const ImportOptions& o);

/// ImageCLEF 2014 Robot Vision: the .mat (v5 or v7.3) struct Configuration
/// {trainingInfo, testInfo: {visualPath, depthPath (cells of file names),
/// class (uint8 1..10), objectAppearance (uint8 8 x N)}, labelClasses (1 x 10
/// cell), labelObjects (1 x 8 cell)}; frame files found under `root`.
/// Sequences "training" (trainingInfo) and "validation" (testInfo, the
/// labelled validation set). Classes: ViDRILO's codes, the .mat's names.
ImportResult importImageClef(const std::string& mat, const std::string& root, const ImportOptions& o);

/// NYU Depth v2's labelled set (nyu_depth_v2_labeled.mat, v7.3): frames read
/// from it by index (images, depths in metres), classes from sceneTypes, a
/// split by scene (the `scenes` instances, every class's instances in name
/// order, each test_every-th to "test", the rest to "train").
ImportResult importNyuMat(const std::string& mat, int test_every, const ImportOptions& o);

/// SUN RGB-D: every folder under `root` (sorted) holding intrinsics.txt,
/// scene.txt, image/*.jpg|png and depth/*.png is a frame; intrinsics are the
/// 3 x 3 K of the toolbox (1-based pixel centres, made 0-based here).
ImportResult importSun(const std::string& root, const ImportOptions& o);

/// TUM RGB-D: `folder` with rgb.txt and depth.txt ("timestamp file" lines, #
/// comments), colour and depth paired by nearest timestamp (TUM's
/// associate.py: greedy by |difference| < max_difference, each used once);
/// frame id and timestamp from the colour image. Labels: `label` for every
/// frame, or a CSV "frame,label" keyed by the colour timestamp as written.
ImportResult importTum(const std::string& folder, const std::string& label, const std::string& labels_csv,
                       double max_difference, const ImportOptions& o);

/// Add the sequences of `fresh` to `base` (read from base_path, validated):
/// the classes must be base's (a fresh sequence of other classes is refused,
/// naming them), so are the camera, depth encoding and objects; relative
/// paths of base are rebased from its folder to out_dir.
Json mergeManifests(const Json& base, const std::string& base_path, const Json& fresh, const std::string& out_dir,
                    const std::string* rename);

/// The classes of a manifest JSON as code,name pairs.
std::vector<std::pair<std::string, std::string>> manifestClasses(const Json& manifest);

// ---- the pure parsers (fuzzed)
/// TUM's list file: (timestamp, file, line) per line; errors name `name` and the line.
struct TumEntry {
  double time = 0;
  std::string stamp, file;  // the timestamp as written, and the file
  int line = 0;
};
std::vector<TumEntry> parseTumList(std::string_view text, const std::string& name);
/// associate.py's pairs (indices into rgb and depth), in colour-time order.
std::vector<std::pair<std::size_t, std::size_t>> associateTum(const std::vector<TumEntry>& rgb,
                                                              const std::vector<TumEntry>& depth, double max_difference);
/// SUN RGB-D's intrinsics.txt: 9 numbers (a row-major 3 x 3 K) -> 0-based camera.
Camera parseSunIntrinsics(std::string_view text, const std::string& name);

}  // namespace semloc
