#include "semloc/manifest.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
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
  const auto& frames = sequence(s);
  bool any_time = false;
  for (const auto& f : frames) any_time |= f.timestamp.has_value();
  t.object_names = objects;
  for (const auto& f : frames) {
    t.id.push_back(f.id);
    t.cloud.push_back(f.cloud);
    t.label.push_back(f.label.empty() ? -1 : classes.index(f.label));
    if (any_time) t.timestamp.push_back(f.timestamp ? *f.timestamp : std::numeric_limits<double>::quiet_NaN());
    for (const auto& o : objects)
      t.objects.push_back(std::find(f.objects.begin(), f.objects.end(), o) != f.objects.end() ? 1 : 0);
  }
  return t;
}

const std::vector<std::string> kManifestKeys = {"semloc_manifest", "name",    "classes", "camera",
                                               "depth_encoding",  "objects", "sequences"};
const std::vector<std::string> kManifestFrameKeys = {"id",    "cloud",     "depth",  "color",  "mat",
                                                    "index", "label", "timestamp", "camera", "objects"};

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

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

void onlyKnownKeys(const Json& obj, const std::vector<std::string>& known, const std::string& path,
                   const std::string& where) {
  for (const auto& [k, _] : obj.items())
    if (std::find(known.begin(), known.end(), k) == known.end())
      fail(path, where + ": unknown key \"" + k + "\" (known keys: " + joined(known) + ")");
}

/// JSON text to a Json, rejecting duplicate keys at any depth (nlohmann keeps
/// the last one silently): "duplicate key "train" in "sequences"".
Json parseStrict(std::string_view text, const std::string& path) {
  struct Level {
    bool object;
    std::string where;  // "" at the top level, else e.g. sequences.train[3]
    std::set<std::string> keys;
    std::string key;    // objects: the key whose value comes next
    long index = -1;    // arrays: the index of the current element
  };
  std::vector<Level> stack;
  // The place of a value that starts now (child of the top of the stack).
  auto child = [&]() -> std::string {
    if (stack.empty()) return "";
    Level& top = stack.back();
    if (top.object) return top.where.empty() ? top.key : top.where + "." + top.key;
    return top.where + "[" + std::to_string(++top.index) + "]";
  };
  auto cb = [&](int, Json::parse_event_t ev, Json& parsed) -> bool {
    switch (ev) {
      case Json::parse_event_t::object_start:
      case Json::parse_event_t::array_start: {
        // a manifest is 4 levels deep; deeper is not one (and the places would grow quadratically)
        if (stack.size() >= 32) fail(path, "not a manifest: JSON nested deeper than 32 levels");
        std::string w = child();
        stack.push_back({ev == Json::parse_event_t::object_start, std::move(w), {}, {}, -1});
        break;
      }
      case Json::parse_event_t::object_end:
      case Json::parse_event_t::array_end:
        if (!stack.empty()) stack.pop_back();
        break;
      case Json::parse_event_t::key: {
        Level& top = stack.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second)
          fail(path, "duplicate key \"" + top.key + "\" " +
                         (top.where.empty() ? std::string("at the top level") : "in \"" + top.where + "\""));
        break;
      }
      case Json::parse_event_t::value:
        if (!stack.empty() && !stack.back().object) ++stack.back().index;
        break;
    }
    return true;
  };
  try {
    return Json::parse(text.begin(), text.end(), cb);
  } catch (const Json::parse_error& e) {
    fail(path, std::string("not valid JSON: ") + e.what());
  }
}

}  // namespace

Manifest loadManifest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open manifest");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, "cannot read manifest");
  return parseManifest(text.str(), path);
}

Manifest parseManifest(std::string_view text, const std::string& path) {
  const Json j = parseStrict(text, path);
  if (!j.is_object()) fail(path, "manifest must be a JSON object");
  onlyKnownKeys(j, kManifestKeys, path, "manifest");
  Manifest m;
  m.path = path;
  if (j.contains("semloc_manifest") && j["semloc_manifest"] != 1)
    fail(path, "unsupported semloc_manifest version " + j["semloc_manifest"].dump());
  if (j.contains("name")) {
    if (!j["name"].is_string() || j["name"].get<std::string>().empty())
      fail(path, "\"name\" must be a non-empty string");
    m.name = j["name"].get<std::string>();
  } else {
    m.name = fs::path(path).parent_path().filename().string();
  }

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

  if (j.contains("camera")) m.camera = cameraFromJson(j["camera"], m.camera, path, "camera");
  if (j.contains("depth_encoding")) m.depth_encoding = DepthEncoding::fromJson(j["depth_encoding"], path, "depth_encoding");
  if (j.contains("objects")) {
    const Json& o = j["objects"];
    if (!o.is_array() || o.empty()) fail(path, "\"objects\" must be a non-empty array of object names");
    for (std::size_t i = 0; i < o.size(); ++i) {
      if (!o[i].is_string() || o[i].get<std::string>().empty())
        fail(path, "objects[" + std::to_string(i) + "] must be a non-empty string");
      if (std::find(m.objects.begin(), m.objects.end(), o[i].get<std::string>()) != m.objects.end())
        fail(path, "objects[" + std::to_string(i) + "]: duplicate object '" + o[i].get<std::string>() + "'");
      m.objects.push_back(o[i].get<std::string>());
    }
  }

  fs::path base = fs::path(path).parent_path();
  const Json& seqs = need(j, "sequences", path, "manifest");
  if (!seqs.is_object() || seqs.empty()) fail(path, "\"sequences\" must be a non-empty object");
  for (const auto& [sname, frames] : seqs.items()) {
    std::string where = "sequences." + sname;
    if (!frames.is_array() || frames.empty()) fail(path, where + " must be a non-empty array of frames");
    std::set<std::string> ids;
    std::map<std::string, std::size_t> clouds;  // resolved source (cloud, depth image, .mat + index) -> first frame
    auto& out = m.sequences[sname];
    auto resolve = [&](const std::string& p) {
      fs::path cp(p);
      return (cp.is_absolute() ? cp : (base / cp)).lexically_normal().string();
    };
    for (std::size_t i = 0; i < frames.size(); ++i) {
      std::string fw = where + "[" + std::to_string(i) + "]";
      ManifestFrame f;
      f.id = needString(frames[i], "id", path, fw);
      onlyKnownKeys(frames[i], kManifestFrameKeys, path, fw);
      const Json& fr = frames[i];
      const int sources = int(fr.contains("cloud")) + int(fr.contains("depth")) + int(fr.contains("mat"));
      if (sources != 1)
        fail(path, fw + ": a frame names one source: \"cloud\" (a PCD), or \"depth\" (+ \"color\") images, or \"mat\" + \"index\"");
      std::string cloud, key;  // what the frame names, for the duplicate check
      if (fr.contains("cloud")) {
        for (const char* k : {"color", "index", "camera"})
          if (fr.contains(k)) fail(path, fw + ": \"" + k + "\" is for image frames, not \"cloud\" ones");
        cloud = needString(fr, "cloud", path, fw);
        f.cloud = key = resolve(cloud);
      } else {
        ImageFrameSource src;
        src.encoding = m.depth_encoding;
        src.camera = fr.contains("camera") ? cameraFromJson(fr["camera"], m.camera, path, fw + ".camera") : m.camera;
        if (fr.contains("depth")) {
          if (fr.contains("index")) fail(path, fw + ": \"index\" is for \"mat\" frames");
          cloud = needString(fr, "depth", path, fw);
          src.depth = key = resolve(cloud);
          if (fr.contains("color")) src.color = resolve(needString(fr, "color", path, fw));
        } else {
          if (fr.contains("color")) fail(path, fw + ": \"color\" is for \"depth\" frames (a .mat frame's colour is in the .mat)");
          cloud = needString(fr, "mat", path, fw);
          src.mat = resolve(cloud);
          if (!fr.contains("index") || !fr["index"].is_number_integer() || fr["index"].get<std::int64_t>() < 0)
            fail(path, fw + ": \"index\" must be a whole number >= 0 (the frame's place in the .mat, from 0)");
          src.index = fr["index"].get<std::int64_t>();
          if (!fr.contains("depth_encoding") && !j.contains("depth_encoding")) src.encoding.kind = "metres";
          cloud += " index " + std::to_string(src.index);
          key = src.mat + "#" + std::to_string(src.index);
        }
        f.cloud = sourceSpec(src);
      }
      if (fr.contains("objects")) {
        const Json& o = fr["objects"];
        if (!o.is_array()) fail(path, fw + ": \"objects\" must be an array of object names");
        for (const auto& x : o) {
          if (!x.is_string()) fail(path, fw + ": \"objects\" must be an array of object names");
          const std::string name = x.get<std::string>();
          if (std::find(m.objects.begin(), m.objects.end(), name) == m.objects.end())
            fail(path, fw + ": object '" + name + "' is not in \"objects\"" +
                           (m.objects.empty() ? " (the manifest declares none)" : " (" + joined(m.objects) + ")"));
          if (std::find(f.objects.begin(), f.objects.end(), name) != f.objects.end())
            fail(path, fw + ": object '" + name + "' listed twice");
          f.objects.push_back(name);
        }
      }
      if (frames[i].contains("label") && !frames[i]["label"].is_null()) {
        f.label = needString(frames[i], "label", path, fw);
        if (m.classes.index(f.label) < 0) fail(path, fw + ": label '" + f.label + "' is not in \"classes\"");
      }
      if (frames[i].contains("timestamp")) {
        const Json& t = frames[i]["timestamp"];
        if (!t.is_number()) fail(path, fw + ": \"timestamp\" must be a number");
        f.timestamp = t.get<double>();
      }
      if (!ids.insert(f.id).second) fail(path, fw + ": duplicate frame id '" + f.id + "'");
      auto [it, fresh] = clouds.emplace(key, i);
      if (!fresh)
        fail(path, fw + (fr.contains("cloud") ? ": cloud '" : ": source '") + cloud + "' is already listed by " + where + "[" + std::to_string(it->second) +
                       "] ('" + out[it->second].id + "')");
      out.push_back(std::move(f));
    }
  }
  return m;
}

namespace {
std::string trimField(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\""), e = s.find_last_not_of(" \t\"");
  return b == std::string_view::npos ? std::string() : std::string(s.substr(b, e - b + 1));
}

/// Lines of a text: (number, content without \r\n).
template <class F>
void forEachLine(std::string_view text, F&& f) {
  std::size_t pos = 0;
  int lineno = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    std::string_view line = text.substr(pos, (nl == std::string_view::npos ? text.size() : nl) - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    f(++lineno, line);
  }
}
}  // namespace

std::vector<LabelRow> parseLabelsCsv(std::string_view text, const std::string& name) {
  std::vector<LabelRow> rows;
  std::set<std::string> seen;
  forEachLine(text, [&](int lineno, std::string_view line) {
    if (line.empty() || line[0] == '#') return;
    const auto comma = line.find(',');
    const std::string where = "line " + std::to_string(lineno);
    if (comma == std::string_view::npos) fail(name, where + ": expected frame,label");
    std::string frame = trimField(line.substr(0, comma)), label = trimField(line.substr(comma + 1));
    if (lineno == 1 && (frame == "frame" || frame == "id")) return;  // header
    if (frame.empty()) fail(name, where + ": empty frame name");
    if (label.empty()) fail(name, where + ": empty label");
    rows.push_back({lineno, std::move(frame), std::move(label)});
  });
  if (rows.empty()) fail(name, "no frames listed");
  return rows;
}

std::vector<std::pair<std::string, std::string>> parseClassesCsv(std::string_view text, const std::string& name) {
  std::vector<std::pair<std::string, std::string>> out;
  forEachLine(text, [&](int lineno, std::string_view line) {
    const std::string t = trimField(line);
    if (t.empty() || t[0] == '#') return;
    const auto comma = line.find(',');
    const std::string code = trimField(line.substr(0, comma));
    const std::string cname = comma == std::string_view::npos ? code : trimField(line.substr(comma + 1));
    if (out.empty() && code == "code") return;  // header
    if (code.empty()) fail(name, "line " + std::to_string(lineno) + ": empty class code");
    for (const auto& [c, _] : out)
      if (c == code) fail(name, "line " + std::to_string(lineno) + ": duplicate class code '" + code + "'");
    out.emplace_back(code, cname.empty() ? code : cname);
  });
  if (out.empty()) fail(name, "no classes listed");
  return out;
}

std::vector<std::pair<std::string, std::string>> readClassesCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open classes CSV");
  std::ostringstream text;
  text << in.rdbuf();
  return parseClassesCsv(text.str(), path);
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
  std::ifstream in(o.csv, std::ios::binary);
  if (!in) fail(o.csv, "cannot open labels CSV");
  std::ostringstream text;
  text << in.rdbuf();
  const std::vector<LabelRow> rows = parseLabelsCsv(text.str(), o.csv);
  // Every label must be a class code; name them all at once, with the way out.
  std::vector<std::string> unknown;
  for (const auto& r : rows)
    if (classes.index(r.label) < 0 && std::find(unknown.begin(), unknown.end(), r.label) == unknown.end())
      unknown.push_back(r.label);
  if (!unknown.empty()) {
    const LabelRow& r = *std::find_if(rows.begin(), rows.end(), [&](const LabelRow& x) { return x.label == unknown[0]; });
    std::string msg = "line " + std::to_string(r.line) + ": label '" + r.label + "' is not a known class code";
    std::string labels;
    for (const auto& u : unknown) labels += (labels.empty() ? "'" : ", '") + u + "'";
    if (o.classes.empty())
      msg += " (without --classes the classes are ViDRILO's ten: " + joined(classes.code) +
             "; give --classes FILE with \"code,name\" lines for your own; labels in this CSV that are not codes: " +
             labels + ")";
    else
      msg += " (classes: " + joined(classes.code) + "; labels in this CSV that are not among them: " + labels + ")";
    fail(o.csv, msg);
  }
  Json frames = Json::array();
  std::set<std::string> seen;
  for (const auto& r : rows) {
    const std::string where = "line " + std::to_string(r.line);
    const std::string& frame = r.frame;
    std::string file = frame.size() > 4 && frame.substr(frame.size() - 4) == ".pcd" ? frame : frame + ".pcd";
    fs::path pcd = fs::path(o.folder) / file;
    if (!fs::exists(pcd)) fail(o.csv, where + ": no such cloud " + pcd.string());
    std::string id = fs::path(file).stem().string();
    if (!seen.insert(id).second) fail(o.csv, where + ": frame '" + id + "' listed twice");
    fs::path rel = fs::absolute(pcd).lexically_relative(fs::absolute(manifest_dir));
    frames.push_back({{"id", id}, {"cloud", rel.string()}, {"label", r.label}});
  }
  if (frames.empty()) fail(o.csv, "no frames listed");
  Json cls = Json::array();
  for (std::size_t i = 0; i < classes.size(); ++i) cls.push_back({{"code", classes.code[i]}, {"name", classes.name[i]}});
  Json j = {{"semloc_manifest", 1}, {"name", o.name}, {"classes", cls}, {"sequences", {{o.sequence, frames}}}};
  return j.dump(2) + "\n";
}

}  // namespace semloc
