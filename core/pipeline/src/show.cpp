#include "semloc/show.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "semloc/error.hpp"
#include "semloc/kmeans.hpp"
#include "semloc/manifest.hpp"
#include "semloc/records.hpp"
#include "semloc/schema.hpp"

namespace semloc {

namespace fs = std::filesystem;

namespace {

bool finitePoint(const PointT& q) { return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z); }

/// The pixel of a point projected with `cam` (rounded to the nearest pixel centre); false behind the camera.
bool project(const Camera& cam, float x, float y, float z, long& u, long& v) {
  if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) || z <= 0) return false;
  u = std::lround(cam.fx * x / z + cam.cx);
  v = std::lround(cam.fy * y / z + cam.cy);
  return true;
}

/// The image of a frame: an organized cloud's points pixel for pixel; an
/// unorganized one projected with `camera` (the nearest point per pixel), or
/// refused (`refusal`) when there is none. A cloud without colour is shaded
/// by depth.
void imageOf(const FrameCloud& f, const Camera* camera, const std::string& refusal, FramePicture& p) {
  const Cloud& c = *f.cloud;
  const bool organized = c.height > 1;
  if (!organized && !camera) fail(f.path, refusal);
  p.width = organized ? static_cast<int>(c.width) : camera->width;
  p.height = organized ? static_cast<int>(c.height) : camera->height;
  const std::size_t n = std::size_t(p.width) * std::size_t(p.height);
  p.rgb.assign(3 * n, 0);
  p.valid.assign(n, 0);
  std::vector<float> depth(n, 0.f);
  float zmin = 0, zmax = 0;
  bool any = false;
  auto put = [&](std::size_t i, const PointT& q) {
    if (p.valid[i] && depth[i] <= q.z) return;  // the nearest point of a pixel
    p.valid[i] = 1;
    depth[i] = q.z;
    p.rgb[3 * i] = q.r;
    p.rgb[3 * i + 1] = q.g;
    p.rgb[3 * i + 2] = q.b;
    zmin = any ? std::min(zmin, q.z) : q.z;
    zmax = any ? std::max(zmax, q.z) : q.z;
    any = true;
  };
  if (organized) {
    for (std::size_t i = 0; i < n; ++i)
      if (finitePoint(c.points[i])) put(i, c.points[i]);
  } else {
    for (const auto& q : c.points) {
      long u = 0, v = 0;
      if (project(*camera, q.x, q.y, q.z, u, v) && u >= 0 && v >= 0 && u < p.width && v < p.height)
        put(std::size_t(v) * p.width + std::size_t(u), q);
    }
  }
  if (!f.has_color)  // near light, far dark
    for (std::size_t i = 0; i < n; ++i)
      if (p.valid[i]) {
        const double t = zmax > zmin ? (depth[i] - zmin) / double(zmax - zmin) : 0.0;
        const auto g = static_cast<std::uint8_t>(std::lround(230.0 - 180.0 * t));
        p.rgb[3 * i] = p.rgb[3 * i + 1] = p.rgb[3 * i + 2] = g;
      }
}

struct FrameKeypoints {
  std::vector<float> xyz, response;
  std::vector<std::int64_t> index, descriptor_keypoint;
  const std::uint32_t* word = nullptr;  // per descriptor; null without a dictionary
};

/// The keypoints into the picture and the PLY; returns how many were described.
std::size_t addKeypoints(const FrameCloud& f, const Camera* camera, const FrameKeypoints& k, std::uint32_t kwords,
                         FrameShow& s) {
  const std::size_t n = k.index.size();
  std::vector<std::int32_t> word(n, -1);
  std::vector<char> described(n, 0);
  for (std::size_t d = 0; d < k.descriptor_keypoint.size(); ++d) {
    const std::int64_t j = k.descriptor_keypoint[d];
    if (j < 0 || static_cast<std::size_t>(j) >= n)
      fail(f.path, "descriptor " + std::to_string(d) + " is at keypoint " + std::to_string(j) + " of " +
                       std::to_string(n));
    described[j] = 1;
    if (k.word) word[j] = static_cast<std::int32_t>(k.word[d]);
  }
  const Cloud& c = *f.cloud;
  const bool organized = c.height > 1;
  const Camera* cam = organized ? &f.camera : camera;
  float rmin = 0, rmax = 0;
  for (std::size_t j = 0; j < n; ++j) {
    rmin = j ? std::min(rmin, k.response[j]) : k.response[j];
    rmax = j ? std::max(rmax, k.response[j]) : k.response[j];
  }
  std::size_t count = 0;
  for (std::size_t j = 0; j < n; ++j) {
    count += described[j] ? 1 : 0;
    long u = -1, v = -1;
    const std::int64_t i = k.index[j];
    if (organized && i >= 0 && static_cast<std::size_t>(i) < c.points.size()) {
      u = static_cast<long>(i % c.width);
      v = static_cast<long>(i / c.width);
    } else if (!cam || !project(*cam, k.xyz[3 * j], k.xyz[3 * j + 1], k.xyz[3 * j + 2], u, v)) {
      u = v = -1;
    }
    if (u >= 0 && v >= 0 && u < s.picture.width && v < s.picture.height)
      s.picture.keypoints.push_back({double(u), double(v), word[j], described[j] != 0, k.response[j]});
    s.xyz.insert(s.xyz.end(), k.xyz.begin() + 3 * j, k.xyz.begin() + 3 * j + 3);
    s.colours.push_back(!described[j] ? kDroppedPly
                        : k.word      ? wordColour(static_cast<std::uint32_t>(word[j]))
                                      : responseColour(rmax > rmin ? (k.response[j] - rmin) / double(rmax - rmin) : 1.0));
    if (k.word) s.words.push_back(word[j]);
  }
  s.picture.k = k.word ? kwords : 0;
  return count;
}

std::string classText(const ClassList& c, std::int32_t i) {
  if (i < 0 || static_cast<std::size_t>(i) >= c.size()) return "?";
  return c.code[i] + (c.name[i] != c.code[i] ? " (" + c.name[i] + ")" : "");
}

void setBars(FrameShow& s, const ClassList& classes, const std::vector<float>& scores, std::int32_t predicted,
             std::int32_t truth, const std::string& title) {
  s.picture.class_codes = classes.code;
  s.picture.class_names = classes.name;
  s.picture.scores = scores;
  s.picture.predicted = predicted;
  s.picture.truth = truth;
  s.picture.scores_title = title;
}

/// False only when both are files here and not the same one (the keypoints
/// record the path as resolved where detect ran: relative to its folder).
bool sameCloud(const std::string& a, const std::string& b) {
  if (a == b) return true;
  std::error_code ec;
  if (!fs::is_regular_file(a, ec) || !fs::is_regular_file(b, ec)) return true;
  return fs::equivalent(a, b, ec);
}

/// Whether the manifest's JSON gives a "camera" (else its camera is the default one).
bool manifestGivesCamera(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    const Json j = Json::parse(ss.str());
    return j.is_object() && j.contains("camera");
  } catch (const std::exception&) {
    return false;  // loadManifest has read it: not reached
  }
}

}  // namespace

std::string showStem(const std::string& id) {
  std::string s = id;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  if (s.empty() || s == "." || s == "..") s = "frame" + s;
  return s;
}

FrameShow showFromRun(const ShowRunInputs& in) {
  if (!fs::is_regular_file(in.manifest)) fail(in.manifest, "no such manifest");
  const Manifest m = loadManifest(in.manifest);
  const auto& seq = m.sequence(in.sequence);
  std::size_t fi = seq.size();
  for (std::size_t i = 0; i < seq.size(); ++i)
    if (seq[i].id == in.frame) fi = i;
  if (fi == seq.size())
    fail(in.manifest, "sequence '" + in.sequence + "' has no frame '" + in.frame + "' (" + std::to_string(seq.size()) +
                          " frames" + (seq.empty() ? "" : ": " + seq.front().id + " ... " + seq.back().id) + ")");
  const FrameTable table = m.frameTable(in.sequence);

  // keypoints and descriptors of this sequence, made one from the other
  if (!fs::is_regular_file(in.keypoints)) fail(in.keypoints, "no such keypoints file");
  if (!fs::is_regular_file(in.descriptors)) fail(in.descriptors, "no such descriptors file");
  KeypointReader kr(in.keypoints);
  const KeypointSet& kh = kr.header();
  if (kh.sequence != in.sequence)
    fail(in.keypoints, "holds the keypoints of sequence '" + kh.sequence + "', not of '" + in.sequence + "'");
  if (kh.frames.size() != seq.size() || kh.frames.id[fi] != in.frame)
    fail(in.keypoints, "lists other frames than sequence '" + in.sequence + "' of " + in.manifest + " (" +
                           std::to_string(kh.frames.size()) + " frames, the manifest " +
                           std::to_string(seq.size()) + ")");
  if (!sameCloud(kh.frames.cloud[fi], seq[fi].cloud))
    fail(in.keypoints, "frame '" + in.frame + "' was read from " + kh.frames.cloud[fi] + ", the manifest " +
                           in.manifest + " names " + seq[fi].cloud);
  DescriptorReader dr(in.descriptors);
  const DescriptorHeader& dh = dr.header();
  if (dh.sequence != kh.sequence)
    fail(in.descriptors, "holds the descriptors of sequence '" + dh.sequence + "', the keypoints " + in.keypoints +
                             " are of '" + kh.sequence + "'");
  if (dh.frames.id != kh.frames.id)
    fail(in.descriptors, "lists other frames than the keypoints " + in.keypoints);
  if (dh.detector != kh.detector)
    fail(in.descriptors, "was made at keypoints of detector " + dh.detector + ", the keypoints " + in.keypoints +
                             " are of " + kh.detector);
  if (!dh.recipe.empty()) {
    const Recipe r = Recipe::parse(dh.recipe, in.descriptors);
    const Json kp = kh.prov.params.value("detector_params", Json::object());
    if (r.detector_params != kp)
      fail(in.descriptors, "was made at keypoints of detector parameters " + r.detector_params.dump() +
                               ", the keypoints " + in.keypoints + " were detected with " + kp.dump());
  }
  const std::uint64_t nkp = kh.offsets[fi + 1] - kh.offsets[fi];
  if (dh.keypoints[fi] != nkp)
    fail(in.descriptors, "frame '" + in.frame + "' was described at " + std::to_string(dh.keypoints[fi]) +
                             " keypoints, the keypoints " + in.keypoints + " have " + std::to_string(nkp));

  std::optional<Dictionary> dict;
  if (!in.dictionary.empty()) {
    if (!fs::is_regular_file(in.dictionary)) fail(in.dictionary, "no such dictionary file");
    dict = readDictionary(in.dictionary);
    if (dict->feature != dh.feature || dict->dim != dh.dim)
      fail(in.dictionary, "is a dictionary of " + dict->feature + " (dimension " + std::to_string(dict->dim) +
                              "), the descriptors " + in.descriptors + " are " + dh.feature + " (dimension " +
                              std::to_string(dh.dim) + ")");
    if (!dict->recipe.empty() && !dh.recipe.empty() && Json::parse(dict->recipe) != Json::parse(dh.recipe))
      fail(in.dictionary, "was trained on descriptors made differently (" + dict->recipe + ") from " +
                              in.descriptors + " (" + dh.recipe + ")");
  }
  std::optional<PredictionArtifact> pred;
  if (!in.predictions.empty()) {
    if (!fs::is_regular_file(in.predictions)) fail(in.predictions, "no such predictions file");
    pred = readPredictions(in.predictions);
    if (pred->sequence != in.sequence)
      fail(in.predictions, "holds the predictions of sequence '" + pred->sequence + "', not of '" + in.sequence + "'");
    if (pred->frames.id != kh.frames.id) fail(in.predictions, "lists other frames than the keypoints " + in.keypoints);
    if (pred->classes.code != m.classes.code)
      fail(in.predictions, "has other classes than the manifest " + in.manifest);
  }

  // everything checked: the frame
  const FrameCloud frame = loadFrame(seq[fi].cloud, m.camera);
  FrameShow s;
  const bool camera = manifestGivesCamera(in.manifest);
  imageOf(frame, camera ? &m.camera : nullptr,
          "is an unorganized cloud and the manifest " + in.manifest +
              " gives no camera to project it with: add its \"camera\" (docs/manifest.md)",
          s.picture);
  FrameKeypoints k;
  kr.frame(fi, k.xyz, k.index, k.response);
  std::vector<float> values;
  dr.read(fi, fi + 1, values, &k.descriptor_keypoint);
  std::vector<std::uint32_t> words;
  if (dict) {
    words.resize(k.descriptor_keypoint.size());
    assignNearest(values.data(), words.size(), dict->centroids.data(), dict->k, dict->dim, words.data());
    k.word = words.data();
  }
  const std::size_t described = addKeypoints(frame, camera ? &m.camera : nullptr, k, dict ? dict->k : 0, s);
  const std::size_t dropped = nkp - described;
  const std::int32_t truth = table.label[fi];
  s.stem = showStem(in.frame);
  auto& cap = s.picture.caption;
  cap.push_back("frame " + in.frame + "   sequence " + in.sequence);
  cap.push_back(kh.detector + " + " + dh.feature + (dict ? ", K = " + std::to_string(dict->k) : ", no dictionary"));
  cap.push_back(std::to_string(nkp) + " keypoints, " + std::to_string(described) + " described, " +
                std::to_string(dropped) + " dropped (white crosses)");
  Json j = {{"frame", in.frame},        {"sequence", in.sequence}, {"keypoints", nkp},
            {"descriptors", described}, {"dropped", dropped},      {"true", truth >= 0 ? m.classes.code[truth] : ""}};
  if (pred) {
    const std::int32_t label = pred->predictions.label[fi];
    const float* row = pred->predictions.scores.row(fi);
    const std::vector<float> scores(row, row + pred->predictions.scores.cols);
    const bool smoothed = pred->prov.stage == "smooth";
    setBars(s, m.classes, scores, label, truth,
            std::string(smoothed ? "smoothed scores" : "scores") + " (" + pred->predictions.score_kind + ")");
    cap.push_back("true " + classText(m.classes, truth) + ", " + (smoothed ? "smoothed " : "") + "predicted " +
                  classText(m.classes, label) + " (" + pred->classifier + ")");
    j["class"] = label >= 0 ? m.classes.code[label] : "";
    j["label"] = label;
    j["score_kind"] = pred->predictions.score_kind;
    Json sj = Json::object();
    for (std::size_t c = 0; c < scores.size(); ++c) sj[m.classes.code[c]] = scores[c];
    j["scores"] = sj;
  } else {
    cap.push_back("true " + classText(m.classes, truth) + " (no predictions given)");
  }
  s.summary = j;
  return s;
}

FrameShow showLive(const Localization& l, const TrainedRun& run) {
  if (!l.detail && !run.global) fail(l.frame, "localized without detail: nothing to draw");
  FrameShow s;
  const ClassList& classes = run.model.info.classes;
  if (l.detail) {
    const LocalizationDetail& d = *l.detail;
    imageOf(d.frame, &run.camera, "", s.picture);
    FrameKeypoints k;
    k.xyz = d.keypoints.xyz;
    k.index = d.keypoints.index;
    k.response = d.keypoints.response;
    k.descriptor_keypoint = d.descriptor_keypoint;
    k.word = d.word.data();
    addKeypoints(d.frame, &run.camera, k, run.dictionary->k, s);
  } else {
    imageOf(loadFrame(l.frame, run.camera), &run.camera, "", s.picture);
  }
  const std::uint64_t dropped = l.keypoints - std::min(l.keypoints, l.descriptors);
  s.stem = showStem(fs::path(l.frame).stem().string());
  auto& cap = s.picture.caption;
  cap.push_back("frame " + l.frame);
  cap.push_back(run.global ? run.feature + " (global)"
                           : run.detector + " + " + run.feature + ", K = " + std::to_string(run.dictionary->k));
  if (!run.global)
    cap.push_back(std::to_string(l.keypoints) + " keypoints, " + std::to_string(l.descriptors) + " described, " +
                  std::to_string(dropped) + " dropped (white crosses)");
  if (l.smoothed) {
    setBars(s, classes, l.smoothed->scores, l.smoothed->label, -1, "smoothed scores (" + l.score_kind + ")");
    cap.push_back("smoothed predicted " + classText(classes, l.smoothed->label) + ", classifier " +
                  classText(classes, l.label) + " (" + run.model.info.classifier + ")");
  } else {
    setBars(s, classes, l.scores, l.label, -1, "scores (" + l.score_kind + ")");
    cap.push_back("predicted " + classText(classes, l.label) + " (" + run.model.info.classifier + ", live)");
  }
  s.summary = localizationJson(l, classes);
  s.summary["dropped"] = dropped;
  return s;
}

std::vector<std::string> writeFrameShow(FrameShow& s, const std::string& out_dir) {
  const std::string ply = (fs::path(out_dir) / (s.stem + ".ply")).string();
  const std::string png = (fs::path(out_dir) / (s.stem + ".png")).string();
  writeKeypointsPly(ply, s.xyz, s.colours, s.words);
  writeFramePng(png, s.picture);
  s.summary["ply"] = ply;
  s.summary["png"] = png;
  return {png, ply};
}

}  // namespace semloc
