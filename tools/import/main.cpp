// semloc-import: write a manifest for a labelled RGB-D dataset in its own
// layout, naming the dataset's own files (no copies). One subcommand per layout:
//
//   semloc-import pcd       --folder frames/ --csv labels.csv --sequence train --out data/manifest.json
//   semloc-import imageclef --mat ImageCLEF2014.mat --root RobotVision2014/ --out data/manifest.json
//   semloc-import nyu       --mat nyu_depth_v2_labeled.mat --out data/manifest.json
//   semloc-import sun       --root SUNRGBD/kv1/NYUdata --sequence train --out data/manifest.json
//   semloc-import tum       --folder rgbd_dataset_freiburg1_desk --label office --sequence desk --out data/manifest.json
//
// --merge M adds the new sequences to manifest M (keeping M's classes).
// semloc-manifest is `semloc-import pcd` under the name it had before.
// docs/datasets.md has each dataset's origin and the make line that runs it.
#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "semloc/error.hpp"
#include "semloc/importers.hpp"
#include "semloc/manifest.hpp"
#include "semloc/params.hpp"

namespace fs = std::filesystem;
using semloc::Json;
using semloc::fail;

namespace {

Json readJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, "cannot open manifest");
  try {
    return Json::parse(in);
  } catch (const Json::parse_error& e) {
    fail(path, std::string("not valid JSON: ") + e.what());
  }
}

/// Write j to `out` atomically: a temporary name, validated by the reader, renamed.
void writeManifest(const Json& j, const std::string& out) {
  const std::string tmp = out + ".tmp";
  std::error_code ec;
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) fail(tmp, "cannot open for writing");
    f << j.dump(2) << "\n";
    f.flush();
    if (!f) fail(tmp, "write failed");
  }
  try {
    semloc::loadManifest(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, out, ec);
  if (ec) fail(out, "cannot rename from " + tmp + ": " + ec.message());
}

struct Common {
  semloc::ImportOptions o;
  std::string out, classes_csv, merge_path, camera;
  CLI::Option* name_opt = nullptr;
};

void commonOptions(CLI::App& a, Common& c, const std::string& default_sequence) {
  a.add_option("--out", c.out, "manifest to write (may be the --merge file)")->required();
  a.add_option("--sequence", c.o.sequence,
               "sequence name (" + default_sequence + ")");
  c.name_opt = a.add_option("--name", c.o.name, "dataset name (with --merge: the existing name is kept unless --name is given)")
                   ->capture_default_str();
  a.add_option("--classes", c.classes_csv,
               "classes CSV: code,name per line, in order (default: the dataset's own; with --merge, the merged "
               "manifest's)");
  a.add_flag("--skip-unlisted", c.o.skip_unlisted, "leave out frames of classes --classes does not list (default: refuse)");
  a.add_option("--merge", c.merge_path, "existing manifest to add the sequences to (its classes are kept)");
  a.add_option("--camera", c.camera, "intrinsics fx,fy,cx,cy at the images' size (0-based pixel centres) instead of the dataset's");
}

semloc::Camera parseCamera(const std::string& text) {
  std::vector<double> v;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !std::isfinite(x)) throw semloc::Error("--camera '" + text + "': expected fx,fy,cx,cy");
    v.push_back(x);
  }
  if (v.size() != 4 || !(v[0] > 0) || !(v[1] > 0)) throw semloc::Error("--camera '" + text + "': expected fx,fy,cx,cy");
  semloc::Camera c;
  c.fx = v[0];
  c.fy = v[1];
  c.cx = v[2];
  c.cy = v[3];
  return c;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef SEMLOC_MANIFEST_ALIAS
  const std::string prog = "semloc-manifest";
  CLI::App app{"semloc-manifest: build a manifest (JSON) from a folder of .pcd files and a CSV \"frame,label\"\n"
               "(frame = file name with or without .pcd; labels are class codes). One sequence per call;\n"
               "--merge adds it to an existing manifest, keeping its classes. (= semloc-import pcd)",
               prog};
  CLI::App* pcd = &app;
#else
  const std::string prog = "semloc-import";
  CLI::App app{"semloc-import: write a manifest (JSON) for a labelled RGB-D dataset in its own layout, naming\n"
               "its files (no copies). One subcommand per layout; --merge adds to an existing manifest.\n"
               "docs/datasets.md: where each dataset comes from and the make line that runs it.",
               prog};
  app.require_subcommand(1);
  CLI::App* pcd = app.add_subcommand("pcd", "a folder of .pcd files and a CSV \"frame,label\"");
#endif
  Common c;
  std::string folder, csv, mat, root, label, labels;
  int test_every = 3;
  double max_difference = 0.02;
  pcd->add_option("--folder", folder, "folder of .pcd files")->required();
  pcd->add_option("--csv", csv, "labels CSV: frame,label per line (optional header 'frame,label')")->required();
  commonOptions(*pcd, c, "default: default");
#ifndef SEMLOC_MANIFEST_ALIAS
  CLI::App* clef = app.add_subcommand("imageclef", "ImageCLEF 2014 Robot Vision: its .mat (v5 or v7.3) and frame folders");
  clef->add_option("--mat", mat, "the challenge's .mat with the struct Configuration")->required();
  clef->add_option("--root", root, "folder holding trainingDepth/, trainingVisual/, ... (default: the .mat's folder)");
  commonOptions(*clef, c, "default: training and validation; a name here prefixes them");
  CLI::App* nyu = app.add_subcommand("nyu", "NYU Depth v2's labelled set: nyu_depth_v2_labeled.mat (v7.3)");
  nyu->add_option("--mat", mat, "nyu_depth_v2_labeled.mat")->required();
  nyu->add_option("--test-every", test_every,
                  "split by scene: every class's scene instances in name order, each n-th to sequence test, the rest "
                  "to train (0: one sequence 'all')")
      ->capture_default_str();
  commonOptions(*nyu, c, "default: train and test; a name here prefixes them");
  CLI::App* sun = app.add_subcommand("sun", "SUN RGB-D: frame folders (image/, depth/, intrinsics.txt, scene.txt)");
  sun->add_option("--root", root, "folder searched for frame folders")->required();
  commonOptions(*sun, c, "default: default");
  CLI::App* tum = app.add_subcommand("tum", "TUM RGB-D: a sequence folder with rgb.txt and depth.txt");
  tum->add_option("--folder", folder, "the sequence's folder (rgb.txt, depth.txt, rgb/, depth/)")->required();
  tum->add_option("--label", label, "the class code of every frame");
  tum->add_option("--labels", labels, "labels CSV: frame,label with frame = the colour image's timestamp as written");
  tum->add_option("--max-difference", max_difference, "seconds between paired colour and depth images, at most")
      ->capture_default_str();
  commonOptions(*tum, c, "default: default");
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
#ifdef SEMLOC_MANIFEST_ALIAS
  const std::string format = "pcd";
  const std::string who = prog;
  CLI::App* sub = &app;
#else
  CLI::App* sub = app.get_subcommands().front();
  const std::string format = sub->get_name();
  const std::string who = prog + " " + format;
#endif
  const bool rename = c.name_opt->count() > 0;
  // echo the options as given or defaulted
  for (const CLI::Option* opt : sub->get_options()) {
    const std::string n = opt->get_name();
    if (n == "--help" || n == "-h") continue;
    std::string v = opt->count() ? opt->as<std::string>() : opt->get_default_str();
    if (n == "--name" && !c.merge_path.empty()) {
      if (!rename) {
        std::string kept = "(the --merge manifest's)";
        try {
          const Json b = readJson(c.merge_path);
          if (b.is_object() && b.contains("name") && b["name"].is_string()) kept = "'" + b["name"].get<std::string>() + "'";
        } catch (const std::exception&) {
        }
        v = kept + " kept from --merge (no --name given)";
      } else {
        v += " (renames the --merge manifest)";
      }
    }
    if (n == "--classes" && v.empty())
      v = !c.merge_path.empty() ? "(the --merge manifest's)" : format == "pcd" ? "(ViDRILO)" : "(the dataset's)";
    if (n == "--merge" && v.empty()) v = "(none)";
    if (v.empty()) v = "(none)";
    std::cout << who << ": " << n << " = " << v << "\n";
  }
  std::cout.flush();
  try {
    if (!c.classes_csv.empty()) c.o.classes = semloc::readClassesCsv(c.classes_csv);
    if (!c.camera.empty()) c.o.camera = parseCamera(c.camera);
    fs::path out_dir = fs::path(c.out).parent_path();
    if (out_dir.empty()) out_dir = ".";
    out_dir = fs::absolute(out_dir).lexically_normal();
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec) fail(out_dir.string(), "cannot create folder: " + ec.message());
    c.o.manifest_dir = out_dir.string();
    Json base;
    if (!c.merge_path.empty()) {
      base = readJson(c.merge_path);
      semloc::loadManifest(c.merge_path);  // valid before anything else is read
      if (c.o.classes.empty()) c.o.classes = semloc::manifestClasses(base);
    }
    semloc::ImportResult r;
    if (format == "pcd") {
      r = semloc::importPcdFolder(folder, csv, c.o);
    } else if (format == "imageclef") {
      r = semloc::importImageClef(mat, root.empty() ? fs::path(mat).parent_path().string() : root, c.o);
    } else if (format == "nyu") {
      r = semloc::importNyuMat(mat, test_every, c.o);
    } else if (format == "sun") {
      r = semloc::importSun(root, c.o);
    } else {
      r = semloc::importTum(folder, label, labels, max_difference, c.o);
    }
    Json j = r.manifest;
    const Json fresh_seqs = j["sequences"];
    if (!c.merge_path.empty())
      j = semloc::mergeManifests(base, c.merge_path, j, out_dir.string(), rename ? &c.o.name : nullptr);
    writeManifest(j, c.out);
    for (const auto& n : r.notes) std::cout << who << ": " << n << "\n";
    std::size_t total = 0;
    for (const auto& [name, frames] : j["sequences"].items()) total += frames.size();
    for (const auto& [name, frames] : fresh_seqs.items())
      std::cout << who << ": sequence '" << name << "': " << frames.size() << " frames\n";
    std::cout << who << ": " << j["sequences"].size() << " sequence(s), " << total << " frames in " << c.out
              << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << who << ": error: " << e.what() << std::endl;
    return 1;
  }
}
