#pragma once
// A dataset: the class list and named sequences of labelled frames
// (the paper's readConfiguration). JSON, documented in docs/manifest.md.
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "semloc/cloud.hpp"
#include "semloc/rgbd.hpp"
#include "semloc/schema.hpp"

namespace semloc {

struct ManifestFrame {
  std::string id;
  /// The frame's source: a PCD path (absolute or relative to the working
  /// directory, resolved from the manifest's folder), or an image frame's
  /// source spec (semloc/rgbd.hpp) with its paths resolved alike.
  std::string cloud;
  std::string label;   // class code, "" when unlabeled
  std::optional<double> timestamp;  // seconds (any origin), when the manifest gives one
  std::vector<std::string> objects; // names out of Manifest::objects in view in this frame
};

struct Manifest {
  std::string path;
  std::string name;
  ClassList classes;
  Camera camera;
  DepthEncoding depth_encoding;      // of image frames ("depth_encoding"; default millimetres)
  std::vector<std::string> objects;  // the declared objects a frame may list ("objects"; none by default)
  std::map<std::string, std::vector<ManifestFrame>> sequences;

  const std::vector<ManifestFrame>& sequence(const std::string& name) const;  // error lists known names
  /// Frame table of a sequence with labels as class indices, timestamps (when
  /// any frame has one) and object flags (when objects are declared).
  FrameTable frameTable(const std::string& sequence) const;
};

/// Parse and validate: JSON syntax, no duplicate key in any object, no
/// unknown key at the top level or in a frame, required keys, unique class
/// codes, frame ids and cloud files (per sequence), labels that name a class.
/// Errors name the file and the place.
Manifest loadManifest(const std::string& path);
/// The same over the manifest's text; `path` names it in errors and its folder
/// resolves relative cloud paths (nothing is read). The fuzz target calls it.
Manifest parseManifest(std::string_view text, const std::string& path);

/// Keys a manifest may have at the top level and in a frame (for messages and docs).
extern const std::vector<std::string> kManifestKeys, kManifestFrameKeys;

/// One line of a labels CSV ("frame,label").
struct LabelRow {
  int line = 0;
  std::string frame, label;
};
/// The labels CSV's rows (header, blank and # lines skipped, CRLF accepted,
/// surrounding spaces and quotes trimmed); errors name `name` and the line.
/// Labels are not checked against a class list here. Pure: no I/O.
std::vector<LabelRow> parseLabelsCsv(std::string_view text, const std::string& name);
/// A classes CSV ("code,name" per line, optional "code,name" header, blank
/// lines and # comments skipped; name defaults to the code). Pure: no I/O.
std::vector<std::pair<std::string, std::string>> parseClassesCsv(std::string_view text, const std::string& name);
/// Read a classes CSV file and parseClassesCsv it.
std::vector<std::pair<std::string, std::string>> readClassesCsv(const std::string& path);

/// Build a manifest from a folder of .pcd files and a CSV "frame,label"
/// (frame = file name with or without .pcd). Used by tools/semloc-manifest.
struct ManifestFromFolderOptions {
  std::string folder, csv, sequence = "default", name = "dataset";
  std::vector<std::pair<std::string, std::string>> classes;  // code,name; empty: ViDRILO's ten
};
std::string manifestFromFolder(const ManifestFromFolderOptions& o, const std::string& manifest_dir);

/// ViDRILO's ten categories in the paper's order.
ClassList vidriloClasses();

}  // namespace semloc
