// semloc-manifest: build a manifest from a folder of .pcd files and a CSV of
// labels ("frame,label" per line), one sequence per call; --merge adds the
// sequence to an existing manifest instead of starting a new one.
//
//   semloc-manifest --folder frames/ --csv labels.csv --sequence train --out data/manifest.json
//   semloc-manifest --folder more/ --csv more.csv --sequence test --merge data/manifest.json --out data/manifest.json
#include <CLI/CLI.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "semloc/error.hpp"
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

/// Add the (only) sequence of `fresh` to `base`, read from `base_path`; relative
/// cloud paths of `base` are rebased from its folder to `out_dir`.
Json merge(Json base, const std::string& base_path, const Json& fresh, const fs::path& out_dir,
           const std::string* rename) {
  semloc::loadManifest(base_path);  // validates the existing manifest, errors name it
  const auto codes = [](const Json& classes) {
    std::vector<std::string> c;
    for (const auto& x : classes) c.push_back(x.at("code").get<std::string>());
    return c;
  };
  if (codes(base.at("classes")) != codes(fresh.at("classes")))
    fail(base_path, "its classes differ from the new sequence's classes (use --classes with the same list)");
  const fs::path base_dir = fs::absolute(fs::path(base_path)).parent_path();
  for (auto& [name, frames] : base.at("sequences").items())
    for (auto& f : frames) {
      const fs::path c(f.at("cloud").get<std::string>());
      if (c.is_relative()) f["cloud"] = (base_dir / c).lexically_normal().lexically_relative(out_dir).string();
    }
  for (const auto& [name, frames] : fresh.at("sequences").items()) {
    if (base["sequences"].contains(name)) fail(base_path, "already has a sequence '" + name + "'");
    base["sequences"][name] = frames;
  }
  if (rename) base["name"] = *rename;
  return base;
}

}  // namespace

int main(int argc, char** argv) {
  semloc::ManifestFromFolderOptions o;
  std::string out, classes_csv, merge_path;
  CLI::App app{"semloc-manifest: build a manifest (JSON) from a folder of .pcd files and a CSV \"frame,label\"\n"
               "(frame = file name with or without .pcd; labels are class codes). One sequence per call;\n"
               "--merge adds it to an existing manifest.",
               "semloc-manifest"};
  app.add_option("--folder", o.folder, "Folder of .pcd files")->required();
  app.add_option("--csv", o.csv, "Labels CSV: frame,label per line (optional header 'frame,label')")->required();
  app.add_option("--sequence", o.sequence, "Sequence name")->capture_default_str();
  auto* name_opt = app.add_option("--name", o.name,
                                  "Dataset name (with --merge: the existing name is kept unless --name is given)")
                       ->capture_default_str();
  app.add_option("--classes", classes_csv, "Classes CSV: code,name per line (default: ViDRILO's ten)");
  app.add_option("--merge", merge_path, "Existing manifest to add the sequence to");
  app.add_option("--out", out, "Manifest to write (may be the --merge file)")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  const bool rename = name_opt->count() > 0;
  std::string name_echo = o.name;
  if (!merge_path.empty() && !rename) {
    // the name that will be kept (read without validation here: merge() validates it)
    std::string kept = "(the --merge manifest's)";
    try {
      const Json b = readJson(merge_path);
      if (b.is_object() && b.contains("name") && b["name"].is_string()) kept = "'" + b["name"].get<std::string>() + "'";
    } catch (const std::exception&) {
    }
    name_echo = kept + " kept from --merge (no --name given)";
  } else if (!merge_path.empty()) {
    name_echo = o.name + " (renames the --merge manifest)";
  }
  std::cout << "semloc-manifest: --folder = " << o.folder << "\nsemloc-manifest: --csv = " << o.csv
            << "\nsemloc-manifest: --sequence = " << o.sequence << "\nsemloc-manifest: --name = " << name_echo
            << "\nsemloc-manifest: --classes = " << (classes_csv.empty() ? "(ViDRILO)" : classes_csv)
            << "\nsemloc-manifest: --merge = " << (merge_path.empty() ? "(none)" : merge_path)
            << "\nsemloc-manifest: --out = " << out << std::endl;
  try {
    if (!classes_csv.empty()) o.classes = semloc::readClassesCsv(classes_csv);
    fs::path out_dir = fs::path(out).parent_path();
    if (out_dir.empty()) out_dir = ".";
    out_dir = fs::absolute(out_dir).lexically_normal();
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec) fail(out_dir.string(), "cannot create folder: " + ec.message());
    const std::string text = semloc::manifestFromFolder(o, out_dir.string());
    Json j = Json::parse(text);
    if (!merge_path.empty()) j = merge(readJson(merge_path), merge_path, j, out_dir, rename ? &o.name : nullptr);
    // Write to a temporary name, validate it with the reader, then rename.
    const std::string tmp = out + ".tmp";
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
    std::size_t total = 0;
    for (const auto& [name, frames] : j["sequences"].items()) total += frames.size();
    std::cout << "semloc-manifest: sequence '" << o.sequence << "': " << j["sequences"][o.sequence].size()
              << " frames; " << j["sequences"].size() << " sequence(s), " << total << " frames in " << out << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "semloc-manifest: error: " << e.what() << std::endl;
    return 1;
  }
}
