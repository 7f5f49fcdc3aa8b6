#pragma once
// A dataset: the class list and named sequences of labelled frames
// (the paper's readConfiguration). JSON, documented in docs/manifest.md.
#include <map>
#include <string>
#include <vector>

#include "semloc/cloud.hpp"
#include "semloc/schema.hpp"

namespace semloc {

struct ManifestFrame {
  std::string id;
  std::string cloud;   // absolute or relative to the working directory (resolved from the manifest's folder)
  std::string label;   // class code, "" when unlabeled
};

struct Manifest {
  std::string path;
  std::string name;
  ClassList classes;
  Camera camera;
  std::map<std::string, std::vector<ManifestFrame>> sequences;

  const std::vector<ManifestFrame>& sequence(const std::string& name) const;  // error lists known names
  /// Frame table of a sequence with labels as class indices.
  FrameTable frameTable(const std::string& sequence) const;
};

/// Parse and validate: JSON syntax, required keys, unique class codes and
/// frame ids, labels that name a class. Errors name the file and the place.
Manifest loadManifest(const std::string& path);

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
