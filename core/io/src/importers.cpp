#include "semloc/importers.hpp"

#include <matio.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "semloc/error.hpp"
#include "semloc/rgbd.hpp"

namespace semloc {

namespace fs = std::filesystem;

namespace {

std::string readText(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot open ") + what);
  std::ostringstream t;
  t << in.rdbuf();
  if (in.bad()) fail(path, std::string("cannot read ") + what);
  return t.str();
}

std::string relativeTo(const fs::path& p, const std::string& dir) {
  return fs::absolute(p).lexically_normal().lexically_relative(fs::absolute(dir).lexically_normal()).string();
}

/// Intrinsics given for images of w x h (--camera): the size they hold at.
Camera atSize(Camera c, int w, int h) {
  c.width = w;
  c.height = h;
  return c;
}


/// Classes of the manifest: the options' list, or the dataset's (code, name) in
/// their order. `used` are the codes the frames carry; unlisted ones are
/// refused (or the frames dropped with skip_unlisted: `keep` says which).
struct ClassPlan {
  std::vector<std::pair<std::string, std::string>> classes;
  bool keep(const std::string& code) const {
    return std::any_of(classes.begin(), classes.end(), [&](const auto& c) { return c.first == code; });
  }
};

ClassPlan planClasses(const ImportOptions& o, const std::vector<std::pair<std::string, std::string>>& dataset,
                      const std::vector<std::string>& used, const std::string& file, std::vector<std::string>& notes) {
  ClassPlan p;
  p.classes = o.classes.empty() ? dataset : o.classes;
  std::vector<std::string> unknown;
  for (const auto& u : used)
    if (!p.keep(u) && std::find(unknown.begin(), unknown.end(), u) == unknown.end()) unknown.push_back(u);
  if (!unknown.empty()) {
    std::string list;
    for (const auto& u : unknown) list += (list.empty() ? "'" : ", '") + u + "'";
    if (!o.skip_unlisted)
      fail(file, "classes " + list + " of the dataset are not among the manifest's classes (" +
                     std::to_string(p.classes.size()) +
                     " given); add them to --classes, or --skip-unlisted to leave their frames out");
    notes.push_back("left out the frames of classes not listed: " + list);
  }
  if (p.classes.empty()) fail(file, "no classes: the dataset gave none");
  return p;
}

Json classesJson(const ClassPlan& p) {
  Json c = Json::array();
  for (const auto& [code, name] : p.classes) c.push_back({{"code", code}, {"name", name}});
  return c;
}

std::vector<std::pair<std::string, std::string>> sortedSelf(std::vector<std::string> labels) {
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& l : labels) out.emplace_back(l, l);
  return out;
}

// ------------------------------------------------------------------ matio
struct MatFile {
  mat_t* mat = nullptr;
  std::string path;
  explicit MatFile(const std::string& p) : path(p) {
    if (!fs::exists(p)) fail(p, "no such .mat file");
    mat = Mat_Open(p.c_str(), MAT_ACC_RDONLY);
    if (!mat) fail(p, "cannot open as a MATLAB .mat file (v5 or v7.3)");
  }
  ~MatFile() {
    if (mat) Mat_Close(mat);
  }
  MatFile(const MatFile&) = delete;
  MatFile& operator=(const MatFile&) = delete;
};
struct VarDel {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using Var = std::unique_ptr<matvar_t, VarDel>;

std::size_t elements(const matvar_t* v) {
  std::size_t n = 1;
  for (int i = 0; i < v->rank; ++i) n *= v->dims[i];
  return n;
}

std::string dimsText(const matvar_t* v) {
  std::string s;
  for (int i = 0; i < v->rank; ++i) s += (i ? " x " : "") + std::to_string(v->dims[i]);
  return s;
}

/// A char array's text (UTF-8/ASCII bytes, or UTF-16 code units as MATLAB writes).
std::string matString(const matvar_t* v, const std::string& file, const std::string& field) {
  if (!v || v->class_type != MAT_C_CHAR) fail(file, field + ": expected a character array");
  const std::size_t n = elements(v);
  std::string s;
  if (n && !v->data) fail(file, field + ": character array without data");
  // libmatio sizes the buffer by the data's own tag, which a damaged file can make disagree with the dims
  auto held = [&](std::size_t width) {
    if (n > v->nbytes / width) fail(file, field + ": " + dimsText(v) + " characters but " + std::to_string(v->nbytes) + " bytes");
  };
  switch (v->data_type) {
    case MAT_T_UINT8:
    case MAT_T_INT8:
    case MAT_T_UTF8:
      held(1);
      s.assign(static_cast<const char*>(v->data), n);
      break;
    case MAT_T_UINT16:
    case MAT_T_INT16:
    case MAT_T_UTF16: {
      held(2);
      const auto* c = static_cast<const std::uint16_t*>(v->data);
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint16_t u = c[i];
        if (u < 0x80) {
          s += static_cast<char>(u);
        } else if (u < 0x800) {
          s += static_cast<char>(0xC0 | (u >> 6));
          s += static_cast<char>(0x80 | (u & 0x3F));
        } else {
          s += static_cast<char>(0xE0 | (u >> 12));
          s += static_cast<char>(0x80 | ((u >> 6) & 0x3F));
          s += static_cast<char>(0x80 | (u & 0x3F));
        }
      }
      break;
    }
    default:
      fail(file, field + ": character array of an unexpected data type");
  }
  return s;
}

std::vector<std::string> cellStrings(matvar_t* v, const std::string& file, const std::string& field) {
  if (!v || v->class_type != MAT_C_CELL) fail(file, field + ": expected a cell array of strings");
  const std::size_t n = elements(v);
  if (n && (!v->data || n > v->nbytes / sizeof(matvar_t*)))
    fail(file, field + ": " + dimsText(v) + " cells but " + std::to_string(v->nbytes) + " bytes of them");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n; ++i) {
    matvar_t* c = Mat_VarGetCell(v, static_cast<int>(i));
    const std::string where = field + "{" + std::to_string(i + 1) + "}";
    if (!c) fail(file, where + ": missing cell");
    out.push_back(matString(c, file, where));
  }
  return out;
}

/// Numeric array as doubles (any numeric class), column-major as stored.
std::vector<double> matNumbers(const matvar_t* v, const std::string& file, const std::string& field) {
  if (!v) fail(file, field + ": missing");
  const std::size_t n = elements(v);
  std::vector<double> out;
  if (n && !v->data) fail(file, field + ": numeric array without data");
  if (v->isComplex) fail(file, field + ": complex values");
  auto copy = [&](auto* p) {
    if (n > v->nbytes / sizeof(*p)) fail(file, field + ": " + dimsText(v) + " values but " + std::to_string(v->nbytes) + " bytes");
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
  };
  switch (v->class_type) {
    case MAT_C_DOUBLE: copy(static_cast<const double*>(v->data)); break;
    case MAT_C_SINGLE: copy(static_cast<const float*>(v->data)); break;
    case MAT_C_INT8: copy(static_cast<const std::int8_t*>(v->data)); break;
    case MAT_C_UINT8: copy(static_cast<const std::uint8_t*>(v->data)); break;
    case MAT_C_INT16: copy(static_cast<const std::int16_t*>(v->data)); break;
    case MAT_C_UINT16: copy(static_cast<const std::uint16_t*>(v->data)); break;
    case MAT_C_INT32: copy(static_cast<const std::int32_t*>(v->data)); break;
    case MAT_C_UINT32: copy(static_cast<const std::uint32_t*>(v->data)); break;
    case MAT_C_INT64: copy(static_cast<const std::int64_t*>(v->data)); break;
    case MAT_C_UINT64: copy(static_cast<const std::uint64_t*>(v->data)); break;
    case MAT_C_CHAR:
      if (v->data_type == MAT_T_UINT8 || v->data_type == MAT_T_UTF8) {
        copy(static_cast<const std::uint8_t*>(v->data));
        break;
      }
      [[fallthrough]];
    default:
      fail(file, field + ": expected a numeric array");
  }
  for (double x : out)
    if (!std::isfinite(x)) fail(file, field + ": a value is not finite");
  return out;
}

matvar_t* field(matvar_t* s, const char* name, const std::string& file, const std::string& where) {
  if (!s || s->class_type != MAT_C_STRUCT) fail(file, where + ": expected a struct");
  // libmatio 1.5.23 can return a damaged struct with fields but no names, and strcmp's a null name
  if (Mat_VarGetNumberOfFields(s) > 0 && !Mat_VarGetStructFieldnames(s)) fail(file, where + ": a struct whose fields have no names");
  matvar_t* f = Mat_VarGetStructFieldByName(s, name, 0);
  if (!f) fail(file, where + ": has no field '" + name + "'");
  return f;
}

/// A frame file of an ImageCLEF part: as written (relative to root), or in the
/// part's folder (trainingDepth/, validationVisual/, ...).
fs::path findClefFile(const fs::path& root, const std::string& name, const std::string& kind,
                      const std::string& file, const std::string& where) {
  const fs::path n(name);
  std::vector<fs::path> tried{n.is_absolute() ? n : root / n};
  for (const char* part : {"training", "validation", "test"})
    tried.push_back(root / (std::string(part) + kind) / n.filename());
  for (const auto& p : tried)
    if (fs::exists(p)) return p;
  fail(file, where + ": no file '" + name + "' under " + root.string() + " (looked for " + tried[0].string() +
                 " and <training|validation|test>" + kind + "/" + n.filename().string() + ")");
}

}  // namespace

std::vector<std::pair<std::string, std::string>> manifestClasses(const Json& manifest) {
  std::vector<std::pair<std::string, std::string>> c;
  for (const auto& x : manifest.at("classes"))
    c.emplace_back(x.at("code").get<std::string>(), x.value("name", x.at("code").get<std::string>()));
  return c;
}

// ------------------------------------------------------------------ PCD folder
ImportResult importPcdFolder(const std::string& folder, const std::string& csv, const ImportOptions& o) {
  ManifestFromFolderOptions f;
  f.folder = folder;
  f.csv = csv;
  f.sequence = o.sequence.empty() ? "default" : o.sequence;
  f.name = o.name;
  f.classes = o.classes;
  ImportResult r;
  r.manifest = Json::parse(manifestFromFolder(f, o.manifest_dir));
  return r;
}

// ------------------------------------------------------------------ ImageCLEF 2014
ImportResult importImageClef(const std::string& mat_path, const std::string& root, const ImportOptions& o) {
  MatFile mf(mat_path);
  Var conf(Mat_VarRead(mf.mat, "Configuration"));
  if (!conf) fail(mat_path, "has no variable 'Configuration' (the ImageCLEF 2014 struct)");
  const std::vector<std::string> class_names =
      cellStrings(field(conf.get(), "labelClasses", mat_path, "Configuration"), mat_path, "Configuration.labelClasses");
  const std::vector<std::string> objects =
      cellStrings(field(conf.get(), "labelObjects", mat_path, "Configuration"), mat_path, "Configuration.labelObjects");
  // ViDRILO's codes in the paper's order, which is the challenge's order of labelClasses
  const ClassList vid = vidriloClasses();
  std::vector<std::pair<std::string, std::string>> dataset;
  for (std::size_t i = 0; i < class_names.size(); ++i)
    dataset.emplace_back(class_names.size() == vid.size() ? vid.code[i] : class_names[i], class_names[i]);
  ImportResult r;
  struct Part {
    const char* field;
    std::string sequence;
  };
  const Part parts[] = {{"trainingInfo", "training"}, {"testInfo", "validation"}};
  struct Frame {
    std::string seq, id, cloud, code;
    std::vector<std::string> objects;
  };
  std::vector<Frame> frames;
  std::vector<std::string> used;
  for (const Part& part : parts) {
    const std::string where = std::string("Configuration.") + part.field;
    matvar_t* info = Mat_VarGetStructFieldByName(conf.get(), part.field, 0);
    if (!info) {
      r.notes.push_back(where + " absent: no sequence '" + part.sequence + "'");
      continue;
    }
    const auto depth = cellStrings(field(info, "depthPath", mat_path, where), mat_path, where + ".depthPath");
    const auto visual = cellStrings(field(info, "visualPath", mat_path, where), mat_path, where + ".visualPath");
    matvar_t* cls_var = field(info, "class", mat_path, where);
    const auto cls = matNumbers(cls_var, mat_path, where + ".class");
    matvar_t* obj_var = field(info, "objectAppearance", mat_path, where);
    const auto obj = matNumbers(obj_var, mat_path, where + ".objectAppearance");
    const std::size_t n = depth.size();
    if (visual.size() != n || cls.size() != n)
      fail(mat_path, where + ": depthPath has " + std::to_string(n) + " entries, visualPath " +
                         std::to_string(visual.size()) + ", class " + std::to_string(cls.size()));
    if (obj_var->rank != 2 || obj_var->dims[0] != objects.size() || obj_var->dims[1] != n)
      fail(mat_path, where + ".objectAppearance is " + dimsText(obj_var) + ", expected " +
                         std::to_string(objects.size()) + " x " + std::to_string(n) + " (labelObjects x frames)");
    const std::string seq = o.sequence.empty() ? part.sequence : o.sequence + "_" + part.sequence;
    for (std::size_t i = 0; i < n; ++i) {
      const std::string fw = where + " frame " + std::to_string(i + 1);
      const double c = cls[i];
      if (c != std::floor(c) || c < 1 || c > static_cast<double>(class_names.size()))
        fail(mat_path, fw + ": class " + std::to_string(c) + " is not 1.." + std::to_string(class_names.size()) +
                           " (labelClasses)");
      const fs::path pcd = findClefFile(root, depth[i], "Depth", mat_path, fw + ".depthPath");
      findClefFile(root, visual[i], "Visual", mat_path, fw + ".visualPath");
      Frame f{seq, pcd.stem().string(), relativeTo(pcd, o.manifest_dir), dataset[static_cast<std::size_t>(c) - 1].first, {}};
      for (std::size_t k = 0; k < objects.size(); ++k) {
        const double v = obj[k + objects.size() * i];  // column-major: (object, frame)
        if (v != 0 && v != 1)
          fail(mat_path, fw + ": objectAppearance(" + std::to_string(k + 1) + ", " + std::to_string(i + 1) +
                             ") is " + std::to_string(v) + ", expected 0 or 1");
        if (v == 1) f.objects.push_back(objects[k]);
      }
      used.push_back(f.code);
      frames.push_back(std::move(f));
    }
  }
  if (frames.empty()) fail(mat_path, "Configuration has neither trainingInfo nor testInfo frames");
  const ClassPlan plan = planClasses(o, dataset, used, mat_path, r.notes);
  Json seqs = Json::object();
  std::map<std::string, std::set<std::string>> ids;
  for (const auto& f : frames) {
    if (!plan.keep(f.code)) continue;
    if (!ids[f.seq].insert(f.id).second) fail(mat_path, "sequence " + f.seq + ": frame '" + f.id + "' listed twice");
    seqs[f.seq].push_back({{"id", f.id}, {"cloud", f.cloud}, {"label", f.code}, {"objects", f.objects}});
  }
  Json objs = objects;
  r.manifest = {{"semloc_manifest", 1}, {"name", o.name}, {"classes", classesJson(plan)}, {"objects", objs},
                {"sequences", seqs}};
  if (o.camera) r.manifest["camera"] = cameraJson(*o.camera);
  return r;
}

// ------------------------------------------------------------------ NYU Depth v2
ImportResult importNyuMat(const std::string& mat_path, int test_every, const ImportOptions& o) {
  if (test_every < 0 || test_every == 1) throw Error("NYU split: --test-every must be 0 (no split) or at least 2");
  MatFile mf(mat_path);
  Var depths(Mat_VarReadInfo(mf.mat, "depths"));
  if (!depths) fail(mat_path, "has no variable 'depths' (NYU Depth v2's labelled .mat)");
  if (depths->rank != 3) fail(mat_path, "depths is " + dimsText(depths.get()) + ", expected H x W x N");
  Var images(Mat_VarReadInfo(mf.mat, "images"));
  if (!images) fail(mat_path, "has no variable 'images'");
  const std::size_t H = depths->dims[0], W = depths->dims[1], N = depths->dims[2];
  if (images->rank != 4 || images->dims[0] != H || images->dims[1] != W || images->dims[2] != 3 || images->dims[3] != N)
    fail(mat_path, "images is " + dimsText(images.get()) + ", expected " + std::to_string(H) + " x " +
                       std::to_string(W) + " x 3 x " + std::to_string(N) + " (the depths' H x W x N)");
  if (images->class_type != MAT_C_UINT8) fail(mat_path, "images: expected uint8");
  if (depths->class_type != MAT_C_SINGLE && depths->class_type != MAT_C_DOUBLE)
    fail(mat_path, "depths: expected single or double (metres)");
  if (Mat_GetVersion(mf.mat) != MAT_FT_MAT73)
    fail(mat_path, "is not a v7.3 (HDF5) .mat: semloc reads NYU's frames from one by index (save it with -v7.3)");
  Var types_var(Mat_VarRead(mf.mat, "sceneTypes"));
  if (!types_var) fail(mat_path, "has no variable 'sceneTypes'");
  const auto types = cellStrings(types_var.get(), mat_path, "sceneTypes");
  Var scenes_var(Mat_VarRead(mf.mat, "scenes"));
  if (!scenes_var) fail(mat_path, "has no variable 'scenes' (the scene instances the split keeps together)");
  const auto scenes = cellStrings(scenes_var.get(), mat_path, "scenes");
  if (types.size() != N || scenes.size() != N)
    fail(mat_path, "sceneTypes has " + std::to_string(types.size()) + " entries and scenes " +
                       std::to_string(scenes.size()) + ", for " + std::to_string(N) + " frames");
  ImportResult r;
  const ClassPlan plan = planClasses(o, sortedSelf(types), types, mat_path, r.notes);
  // the split: per class, its scene instances in name order, every test_every-th to test
  std::map<std::string, std::set<std::string>> instances;
  for (std::size_t i = 0; i < N; ++i) instances[types[i]].insert(scenes[i]);
  std::set<std::string> test_scenes;
  if (test_every > 0)
    for (const auto& [t, inst] : instances) {
      std::size_t k = 0;
      for (const auto& s : inst)
        if (++k % static_cast<std::size_t>(test_every) == 0) test_scenes.insert(s);
    }
  const std::string base = o.sequence.empty() ? "" : o.sequence + "_";
  Json seqs = Json::object();
  const std::string rel = relativeTo(mat_path, o.manifest_dir);
  char id[32];
  for (std::size_t i = 0; i < N; ++i) {
    if (!plan.keep(types[i])) continue;
    std::snprintf(id, sizeof id, "%04zu", i);
    const std::string seq = test_every == 0 ? (o.sequence.empty() ? "all" : o.sequence)
                                            : base + (test_scenes.count(scenes[i]) ? "test" : "train");
    seqs[seq].push_back({{"id", id}, {"mat", rel}, {"index", i}, {"label", types[i]}});
  }
  // NYU's toolbox (camera_params.m) with MATLAB's 1-based pixel centres, made 0-based
  Camera cam;
  cam.fx = 5.1885790117450188e+02;
  cam.fy = 5.1946961112127485e+02;
  cam.cx = 3.2558244941119034e+02 - 1;
  cam.cy = 2.5373616633400465e+02 - 1;
  cam.width = static_cast<int>(W);
  cam.height = static_cast<int>(H);
  r.manifest = {{"semloc_manifest", 1},
                {"name", o.name},
                {"classes", classesJson(plan)},
                {"camera", cameraJson(atSize(o.camera ? *o.camera : cam, static_cast<int>(W), static_cast<int>(H)))},
                {"depth_encoding", {{"kind", "metres"}}},
                {"sequences", seqs}};
  r.notes.push_back(std::to_string(instances.size()) + " scene types, " + std::to_string(test_scenes.size()) +
                    " scene instances held out for test");
  return r;
}

// ------------------------------------------------------------------ SUN RGB-D
Camera parseSunIntrinsics(std::string_view text, const std::string& name) {
  std::vector<double> k;
  std::string s(text);
  std::istringstream in(s);
  std::string tok;
  while (in >> tok) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(tok, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != tok.size() || !std::isfinite(v)) fail(name, "'" + tok + "' is not a number (expected a 3 x 3 matrix)");
    k.push_back(v);
  }
  if (k.size() != 9) fail(name, "has " + std::to_string(k.size()) + " numbers, expected 9 (a 3 x 3 matrix K)");
  if (!(k[0] > 0) || !(k[4] > 0) || k[6] != 0 || k[7] != 0 || k[8] != 1)
    fail(name, "is not a pinhole K = [fx 0 cx; 0 fy cy; 0 0 1]");
  Camera c;
  c.fx = k[0];
  c.fy = k[4];
  c.cx = k[2] - 1;  // SUN RGB-D's toolbox (read3dPoints.m) counts pixels from 1
  c.cy = k[5] - 1;
  return c;
}

ImportResult importSun(const std::string& root, const ImportOptions& o) {
  if (!fs::is_directory(root)) fail(root, "not a folder");
  std::vector<fs::path> dirs;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it)
    if (it->is_directory() && fs::exists(it->path() / "intrinsics.txt") && fs::exists(it->path() / "scene.txt"))
      dirs.push_back(it->path());
  std::sort(dirs.begin(), dirs.end());
  if (dirs.empty()) fail(root, "no SUN RGB-D frame folder (one with intrinsics.txt and scene.txt) under it");
  auto one = [](const fs::path& d, std::initializer_list<const char*> exts) {
    std::vector<fs::path> f;
    if (fs::is_directory(d))
      for (const auto& e : fs::directory_iterator(d))
        for (const char* x : exts)
          if (e.is_regular_file() && e.path().extension() == x) f.push_back(e.path());
    if (f.size() != 1)
      fail(d.string(), f.empty() ? "has no image" : "has " + std::to_string(f.size()) + " images, expected one");
    return f[0];
  };
  ImportResult r;
  struct Frame {
    std::string id, scene;
    fs::path depth, color;
    Camera cam;
  };
  std::vector<Frame> frames;
  std::vector<std::string> used;
  for (const auto& d : dirs) {
    Frame f;
    f.id = fs::relative(d, root).generic_string();
    std::string scene = readText((d / "scene.txt").string(), "scene label");
    const auto b = scene.find_first_not_of(" \t\r\n"), e = scene.find_last_not_of(" \t\r\n");
    if (b == std::string::npos) fail((d / "scene.txt").string(), "empty scene label");
    f.scene = scene.substr(b, e - b + 1);
    if (f.scene.find_first_of("\r\n") != std::string::npos)
      fail((d / "scene.txt").string(), "scene label of more than one line");
    f.depth = one(d / "depth", {".png"});
    f.color = one(d / "image", {".jpg", ".png"});
    const std::string kpath = (d / "intrinsics.txt").string();
    f.cam = o.camera ? *o.camera : parseSunIntrinsics(readText(kpath, "intrinsics"), kpath);
    const auto [w, h] = imageSize(f.depth.string());
    f.cam.width = w;
    f.cam.height = h;
    used.push_back(f.scene);
    frames.push_back(std::move(f));
  }
  const ClassPlan plan = planClasses(o, sortedSelf(used), used, root, r.notes);
  Json list = Json::array();
  for (const auto& f : frames)
    if (plan.keep(f.scene))
      list.push_back({{"id", f.id},
                      {"depth", relativeTo(f.depth, o.manifest_dir)},
                      {"color", relativeTo(f.color, o.manifest_dir)},
                      {"camera", cameraJson(f.cam)},
                      {"label", f.scene}});
  if (list.empty()) fail(root, "no frame of a listed class");
  r.manifest = {{"semloc_manifest", 1},
                {"name", o.name},
                {"classes", classesJson(plan)},
                {"depth_encoding", {{"kind", "sun"}, {"depth_scale", 1000}}},
                {"sequences", {{o.sequence.empty() ? "default" : o.sequence, list}}}};
  return r;
}

// ------------------------------------------------------------------ TUM RGB-D
std::vector<TumEntry> parseTumList(std::string_view text, const std::string& name) {
  std::vector<TumEntry> out;
  std::map<std::string, int> seen;
  std::size_t pos = 0;
  int lineno = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    std::string line(text.substr(pos, (nl == std::string_view::npos ? text.size() : nl) - pos));
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto b = line.find_first_not_of(" \t");
    if (b == std::string::npos || line[b] == '#') continue;
    std::istringstream in(line);
    TumEntry e;
    e.line = lineno;
    std::string extra;
    if (!(in >> e.stamp >> e.file) || (in >> extra))
      fail(name, "line " + std::to_string(lineno) + ": expected 'timestamp file'");
    std::size_t used = 0;
    try {
      e.time = std::stod(e.stamp, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != e.stamp.size() || !std::isfinite(e.time) || e.stamp.find_first_not_of("0123456789.") != std::string::npos)
      fail(name, "line " + std::to_string(lineno) + ": timestamp '" + e.stamp + "' is not a plain decimal number");
    if (e.file.find("..") != std::string::npos || (!e.file.empty() && e.file[0] == '/'))
      fail(name, "line " + std::to_string(lineno) + ": file '" + e.file + "' leaves the sequence's folder");
    auto [it, fresh] = seen.emplace(e.stamp, lineno);
    if (!fresh)
      fail(name, "line " + std::to_string(lineno) + ": timestamp " + e.stamp + " is listed twice (line " +
                     std::to_string(it->second) + ")");
    out.push_back(std::move(e));
  }
  if (out.empty()) fail(name, "lists no images");
  return out;
}

std::vector<std::pair<std::size_t, std::size_t>> associateTum(const std::vector<TumEntry>& rgb,
                                                              const std::vector<TumEntry>& depth, double max_difference) {
  // candidate pairs within max_difference, found through the depth times in order
  std::vector<std::size_t> by_time(depth.size());
  for (std::size_t i = 0; i < depth.size(); ++i) by_time[i] = i;
  std::sort(by_time.begin(), by_time.end(), [&](auto a, auto b) { return depth[a].time < depth[b].time; });
  struct Cand {
    double diff;
    std::size_t a, b;
  };
  std::vector<Cand> cand;
  for (std::size_t a = 0; a < rgb.size(); ++a) {
    auto lo = std::lower_bound(by_time.begin(), by_time.end(), rgb[a].time - max_difference,
                               [&](std::size_t i, double t) { return depth[i].time < t; });
    for (auto it = lo; it != by_time.end() && depth[*it].time < rgb[a].time + max_difference; ++it) {
      const double d = std::abs(rgb[a].time - depth[*it].time);
      if (d < max_difference) cand.push_back({d, a, *it});
    }
  }
  // greedy by difference (ties: earlier colour, then earlier depth time), each image used once
  std::sort(cand.begin(), cand.end(), [&](const Cand& x, const Cand& y) {
    if (x.diff != y.diff) return x.diff < y.diff;
    if (rgb[x.a].time != rgb[y.a].time) return rgb[x.a].time < rgb[y.a].time;
    return depth[x.b].time < depth[y.b].time;
  });
  std::vector<char> ua(rgb.size(), 0), ub(depth.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const auto& c : cand)
    if (!ua[c.a] && !ub[c.b]) {
      ua[c.a] = ub[c.b] = 1;
      out.emplace_back(c.a, c.b);
    }
  std::sort(out.begin(), out.end(), [&](auto x, auto y) { return rgb[x.first].time < rgb[y.first].time; });
  return out;
}

ImportResult importTum(const std::string& folder, const std::string& label, const std::string& labels_csv,
                       double max_difference, const ImportOptions& o) {
  if (!fs::is_directory(folder)) fail(folder, "not a folder");
  if (!(max_difference > 0)) throw Error("TUM: --max-difference must be positive (seconds)");
  if (label.empty() == labels_csv.empty()) throw Error("TUM: give --label (one class for the sequence) or --labels CSV");
  const fs::path dir(folder);
  const std::string rgb_txt = (dir / "rgb.txt").string(), depth_txt = (dir / "depth.txt").string();
  const auto rgb = parseTumList(readText(rgb_txt, "TUM list"), rgb_txt);
  const auto depth = parseTumList(readText(depth_txt, "TUM list"), depth_txt);
  const auto pairs = associateTum(rgb, depth, max_difference);
  ImportResult r;
  if (pairs.empty())
    fail(folder, "no colour and depth image within " + std::to_string(max_difference) + " s of each other");
  std::map<std::string, std::string> labels;
  if (!labels_csv.empty())
    for (const auto& row : parseLabelsCsv(readText(labels_csv, "labels CSV"), labels_csv)) {
      if (!labels.emplace(row.frame, row.label).second)
        fail(labels_csv, "line " + std::to_string(row.line) + ": frame '" + row.frame + "' listed twice");
    }
  std::vector<std::string> used;
  struct Frame {
    std::string id, code;
    double time;
    fs::path depth, color;
  };
  std::vector<Frame> frames;
  for (const auto& [a, b] : pairs) {
    Frame f{rgb[a].stamp, label, rgb[a].time, dir / depth[b].file, dir / rgb[a].file};
    if (!labels_csv.empty()) {
      auto it = labels.find(f.id);
      if (it == labels.end())
        fail(labels_csv, "has no label for frame '" + f.id + "' (" + rgb_txt + " line " + std::to_string(rgb[a].line) + ")");
      f.code = it->second;
    }
    for (const auto& p : {f.depth, f.color})
      if (!fs::exists(p)) fail(p.string(), "no such image (listed in " + (p == f.depth ? depth_txt : rgb_txt) + ")");
    used.push_back(f.code);
    frames.push_back(std::move(f));
  }
  const std::size_t unpaired_rgb = rgb.size() - pairs.size(), unpaired_depth = depth.size() - pairs.size();
  if (unpaired_rgb || unpaired_depth)
    r.notes.push_back(std::to_string(pairs.size()) + " pairs; left out " + std::to_string(unpaired_rgb) +
                      " colour and " + std::to_string(unpaired_depth) + " depth images without a partner within " +
                      std::to_string(max_difference) + " s");
  const ClassPlan plan = planClasses(o, sortedSelf(used), used, labels_csv.empty() ? folder : labels_csv, r.notes);
  Json list = Json::array();
  for (const auto& f : frames)
    if (plan.keep(f.code))
      list.push_back({{"id", f.id},
                      {"depth", relativeTo(f.depth, o.manifest_dir)},
                      {"color", relativeTo(f.color, o.manifest_dir)},
                      {"timestamp", f.time},
                      {"label", f.code}});
  if (list.empty()) fail(folder, "no frame of a listed class");
  r.manifest = {{"semloc_manifest", 1},
                {"name", o.name},
                {"classes", classesJson(plan)},
                {"depth_encoding", {{"kind", "scale"}, {"depth_scale", 5000}}},
                {"sequences", {{o.sequence.empty() ? "default" : o.sequence, list}}}};
  if (o.camera) {
    const auto [w, h] = imageSize(frames.front().depth.string());
    r.manifest["camera"] = cameraJson(atSize(*o.camera, w, h));
  }
  return r;
}

// ------------------------------------------------------------------ merge
Json mergeManifests(const Json& base_in, const std::string& base_path, const Json& fresh, const std::string& out_dir,
                    const std::string* rename) {
  loadManifest(base_path);  // validates the existing manifest, errors name it
  Json base = base_in;
  const auto bc = manifestClasses(base), fc = manifestClasses(fresh);
  std::vector<std::string> missing;
  for (const auto& f : fc)
    if (std::none_of(bc.begin(), bc.end(), [&](const auto& c) { return c.first == f.first; })) missing.push_back(f.first);
  // only the classes the new frames carry matter
  std::set<std::string> carried;
  for (const auto& [_, frames] : fresh.at("sequences").items())
    for (const auto& f : frames)
      if (f.contains("label") && f["label"].is_string()) carried.insert(f["label"].get<std::string>());
  std::string list;
  for (const auto& m : missing)
    if (carried.count(m)) list += (list.empty() ? "'" : ", '") + m + "'";
  if (!list.empty())
    fail(base_path, "has no class " + list + " that the new sequence's frames carry (the merged manifest keeps " +
                        base_path + "'s classes; add them there)");
  for (const char* key : {"camera", "depth_encoding", "objects"}) {
    const Json none;
    const Json& a = base.contains(key) ? base[key] : none;
    const Json& b = fresh.contains(key) ? fresh[key] : none;
    if (a != b && !b.is_null())
      fail(base_path, std::string("its \"") + key + "\" " + (a.is_null() ? "is not given" : a.dump()) +
                          ", the new sequence's is " + b.dump() + ": one manifest has one");
  }
  const fs::path base_dir = fs::absolute(fs::path(base_path)).parent_path();
  const fs::path out = fs::absolute(out_dir).lexically_normal();
  for (auto& [name, frames] : base.at("sequences").items())
    for (auto& f : frames)
      for (const char* key : {"cloud", "depth", "color", "mat"})
        if (f.contains(key)) {
          const fs::path c(f.at(key).get<std::string>());
          if (c.is_relative()) f[key] = (base_dir / c).lexically_normal().lexically_relative(out).string();
        }
  for (const auto& [name, frames] : fresh.at("sequences").items()) {
    if (base["sequences"].contains(name)) fail(base_path, "already has a sequence '" + name + "'");
    base["sequences"][name] = frames;
  }
  if (rename) base["name"] = *rename;
  return base;
}

}  // namespace semloc
