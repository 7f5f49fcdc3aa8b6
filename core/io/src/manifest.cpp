#include "semloc/manifest.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "semloc/error.hpp"

namespace semloc {

namespace fs = std::filesystem;

ClassList vidriloClasses() {
  ClassList c;
  const std::pair<const char*, const char*> ten[] = {
      {"CR", "Corridor"},         {"HA", "Hall"},           {"PO", "Professor Office"},
      {"SO", "Student Office"},   {"TR", "Technical Room"}, {"TO", "Toilet"},
      {"SE", "Secretary Office"}, {"VC", "Video Conference Room"}, {"WH", "Warehouse"},
      {"EA", "Elevator Area"}};
  for (auto [code, name] : ten) {
    c.code.emplace_back(code);
    c.name.emplace_back(name);
  }
  return c;
}

const std::vector<ManifestFrame>& Manifest::sequence(const std::string& s) const {
  auto it = sequences.find(s);
  if (it == sequences.end()) {
    std::string known;
    for (const auto& [n, _] : sequences) known += (known.empty() ? "" : ", ") + n;
    fail(path, "no sequence '" + s + "' (sequences: " + known + ")");
  }
  return it->second;
}

FrameTable Manifest::frameTable(const std::string& s) const {
  FrameTable t;
  for (const auto& f : sequence(s)) {
    t.id.push_back(f.id);
    t.cloud.push_back(f.cloud);
    t.label.push_back(f.label.empty() ? -1 : classes.index(f.label));
  }
  return t;
}

namespace {

const Json& need(const Json& obj, const char* key, const std::string& path, const std::string& where) {
  if (!obj.is_object() || !obj.contains(key)) fail(path, where + ": missing \"" + key + "\"");
  return obj.at(key);
}

std::string needString(const Json& obj, const char* key, const std::string& path, const std::string& where) {
  const Json& v = need(obj, key, path, where);
  if (!v.is_string() || v.get<std::string>().empty())
    fail(path, where + ": \"" + key + "\" must be a non-empty string");
  return v.get<std::string>();
}

}  // namespace

Manifest loadManifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) fail(path, "cannot open manifest");
  Json j;
  try {
    j = Json::parse(in);
  } catch (const Json::parse_error& e) {
    fail(path, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) fail(path, "manifest must be a JSON object");
  Manifest m;
  m.path = path;
  if (j.contains("semloc_manifest") && j["semloc_manifest"] != 1)
    fail(path, "unsupported semloc_manifest version " + j["semloc_manifest"].dump());
  m.name = j.value("name", fs::path(path).parent_path().filename().string());

  const Json& classes = need(j, "classes", path, "manifest");
  if (!classes.is_array() || classes.empty()) fail(path, "\"classes\" must be a non-empty array");
  for (std::size_t i = 0; i < classes.size(); ++i) {
    std::string where = "classes[" + std::to_string(i) + "]";
    std::string code = needString(classes[i], "code", path, where);
    std::string name = classes[i].contains("name") ? needString(classes[i], "name", path, where) : code;
    if (m.classes.index(code) >= 0) fail(path, where + ": duplicate class code '" + code + "'");
    m.classes.code.push_back(code);
    m.classes.name.push_back(name);
  }

  if (j.contains("camera")) {
    const Json& c = j["camera"];
    if (!c.is_object()) fail(path, "\"camera\" must be an object");
    try {
      m.camera.fx = c.value("fx", m.camera.fx);
      m.camera.fy = c.value("fy", m.camera.fy);
      m.camera.cx = c.value("cx", m.camera.cx);
      m.camera.cy = c.value("cy", m.camera.cy);
      m.camera.width = c.value("width", m.camera.width);
      m.camera.height = c.value("height", m.camera.height);
    } catch (const Json::exception& e) {
      fail(path, std::string("camera: ") + e.what());
    }
    if (m.camera.fx <= 0 || m.camera.fy <= 0 || m.camera.width <= 0 || m.camera.height <= 0)
      fail(path, "camera: fx, fy, width and height must be positive");
  }

  fs::path base = fs::path(path).parent_path();
  const Json& seqs = need(j, "sequences", path, "manifest");
  if (!seqs.is_object() || seqs.empty()) fail(path, "\"sequences\" must be a non-empty object");
  for (const auto& [sname, frames] : seqs.items()) {
    std::string where = "sequences." + sname;
    if (!frames.is_array() || frames.empty()) fail(path, where + " must be a non-empty array of frames");
    std::set<std::string> ids;
    auto& out = m.sequences[sname];
    for (std::size_t i = 0; i < frames.size(); ++i) {
      std::string fw = where + "[" + std::to_string(i) + "]";
      ManifestFrame f;
      f.id = needString(frames[i], "id", path, fw);
      std::string cloud = needString(frames[i], "cloud", path, fw);
      fs::path cp(cloud);
      f.cloud = (cp.is_absolute() ? cp : (base / cp)).lexically_normal().string();
      if (frames[i].contains("label") && !frames[i]["label"].is_null()) {
        f.label = needString(frames[i], "label", path, fw);
        if (m.classes.index(f.label) < 0) fail(path, fw + ": label '" + f.label + "' is not in \"classes\"");
      }
      if (!ids.insert(f.id).second) fail(path, fw + ": duplicate frame id '" + f.id + "'");
      out.push_back(std::move(f));
    }
  }
  return m;
}

std::string manifestFromFolder(const ManifestFromFolderOptions& o, const std::string& manifest_dir) {
  if (!fs::is_directory(o.folder)) fail(o.folder, "not a folder");
  ClassList classes;
  if (o.classes.empty()) {
    classes = vidriloClasses();
  } else {
    for (const auto& [c, n] : o.classes) {
      classes.code.push_back(c);
      classes.name.push_back(n);
    }
  }
  std::ifstream in(o.csv);
  if (!in) fail(o.csv, "cannot open labels CSV");
  Json frames = Json::array();
  std::set<std::string> seen;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    auto comma = line.find(',');
    std::string where = "line " + std::to_string(lineno);
    if (comma == std::string::npos) fail(o.csv, where + ": expected frame,label");
    std::string frame = line.substr(0, comma), label = line.substr(comma + 1);
    auto trim = [](std::string s) {
      auto b = s.find_first_not_of(" \t\""), e = s.find_last_not_of(" \t\"");
      return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
    };
    frame = trim(frame);
    label = trim(label);
    if (lineno == 1 && (frame == "frame" || frame == "id")) continue;  // header
    if (frame.empty()) fail(o.csv, where + ": empty frame name");
    if (classes.index(label) < 0) fail(o.csv, where + ": label '" + label + "' is not a known class code");
    std::string file = frame.size() > 4 && frame.substr(frame.size() - 4) == ".pcd" ? frame : frame + ".pcd";
    fs::path pcd = fs::path(o.folder) / file;
    if (!fs::exists(pcd)) fail(o.csv, where + ": no such cloud " + pcd.string());
    std::string id = fs::path(file).stem().string();
    if (!seen.insert(id).second) fail(o.csv, where + ": frame '" + id + "' listed twice");
    fs::path rel = fs::absolute(pcd).lexically_relative(fs::absolute(manifest_dir));
    frames.push_back({{"id", id}, {"cloud", rel.string()}, {"label", label}});
  }
  if (frames.empty()) fail(o.csv, "no frames listed");
  Json cls = Json::array();
  for (std::size_t i = 0; i < classes.size(); ++i) cls.push_back({{"code", classes.code[i]}, {"name", classes.name[i]}});
  Json j = {{"semloc_manifest", 1}, {"name", o.name}, {"classes", cls}, {"sequences", {{o.sequence, frames}}}};
  return j.dump(2) + "\n";
}

}  // namespace semloc
