#include "semloc/schema.hpp"

#include <algorithm>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"

namespace semloc {

int ClassList::index(const std::string& c) const {
  auto it = std::find(code.begin(), code.end(), c);
  return it == code.end() ? -1 : static_cast<int>(it - code.begin());
}

void writeProvenance(H5Group& root, const char* kind, const Provenance& p) {
  root.attr(schema::kArtifact, kind);
  root.attr(schema::kSchema, schema::kSchemaVersion);
  root.attr(schema::kStage, p.stage);
  root.attr(schema::kVersion, SEMLOC_VERSION);
  root.attr(schema::kParams, p.params.dump());
  root.attr(schema::kInputs, p.inputs.dump());
}

Provenance readProvenance(const H5Group& root, const char* expected_kind) {
  if (!root.hasAttr(schema::kArtifact))
    semloc::fail(root.file(), "not a semloc artifact (no semloc_artifact attribute)");
  std::string kind = root.attrString(schema::kArtifact);
  if (kind != expected_kind)
    semloc::fail(root.file(), "is a '" + kind + "' artifact, expected '" + expected_kind + "'");
  auto version = root.attrInt(schema::kSchema);
  if (version != schema::kSchemaVersion)
    semloc::fail(root.file(), "schema version " + std::to_string(version) + ", this semloc reads " +
                                  std::to_string(schema::kSchemaVersion));
  Provenance p;
  p.stage = root.attrString(schema::kStage);
  p.version = root.attrString(schema::kVersion);
  try {
    p.params = Json::parse(root.attrString(schema::kParams));
    p.inputs = Json::parse(root.attrString(schema::kInputs));
  } catch (const Json::exception& e) {
    semloc::fail(root.file(), std::string("bad JSON in provenance attributes: ") + e.what());
  }
  return p;
}

std::string artifactKind(const std::string& path) {
  H5Reader r(path);
  if (!r.root().hasAttr(schema::kArtifact))
    semloc::fail(path, "not a semloc artifact (no semloc_artifact attribute)");
  return r.root().attrString(schema::kArtifact);
}

void writeHeader(H5Group& root, const SequenceHeader& h) {
  root.attr(schema::kSequence, h.sequence);
  auto c = root.group(schema::kClasses);
  c.write("code", h.classes.code);
  c.write("name", h.classes.name);
  auto f = root.group(schema::kFrames);
  f.write("id", h.frames.id);
  f.write("cloud", h.frames.cloud);
  f.write("label", h.frames.label);
}

void readHeader(const H5Group& root, SequenceHeader& h) {
  h.sequence = root.attrString(schema::kSequence);
  auto c = root.openGroup(schema::kClasses);
  c.read("code", h.classes.code);
  c.read("name", h.classes.name);
  if (h.classes.code.size() != h.classes.name.size()) c.fail("", "code and name differ in length");
  auto f = root.openGroup(schema::kFrames);
  f.read("id", h.frames.id);
  f.read("cloud", h.frames.cloud);
  f.read("label", h.frames.label);
  std::size_t n = h.frames.id.size();
  if (h.frames.cloud.size() != n || h.frames.label.size() != n)
    f.fail("", "id, cloud and label differ in length");
  for (auto l : h.frames.label)
    if (l < -1 || l >= static_cast<int>(h.classes.size())) f.fail("label", "label outside the class list");
}

namespace {

void checkOffsets(const H5Group& g, const std::vector<std::uint64_t>& off, std::size_t frames,
                  std::size_t rows) {
  if (off.size() != frames + 1) g.fail("offsets", "expected " + std::to_string(frames + 1) + " entries");
  if (off.front() != 0 || off.back() != rows) g.fail("offsets", "do not span the values");
  for (std::size_t i = 0; i + 1 < off.size(); ++i)
    if (off[i] > off[i + 1]) g.fail("offsets", "not non-decreasing");
}

template <class T>
void expectSize(const H5Group& g, const std::string& name, const std::vector<T>& v, std::size_t n) {
  if (v.size() != n) g.fail(name, "has " + std::to_string(v.size()) + " values, expected " + std::to_string(n));
}

}  // namespace

// ------------------------------------------------------------------ keypoints
void writeKeypoints(const std::string& path, const KeypointSet& k) {
  H5Writer w(path);
  auto& root = w.root();
  writeProvenance(root, schema::kKeypoints, k.prov);
  writeHeader(root, k);
  root.attr("detector", k.detector);
  std::vector<std::uint64_t> count(k.frames.size());
  for (std::size_t i = 0; i < count.size(); ++i) count[i] = k.offsets[i + 1] - k.offsets[i];
  root.openGroup(schema::kFrames).write("count", count);
  auto g = root.group("keypoints");
  g.write("offsets", k.offsets);
  g.write("xyz", k.xyz, {k.index.size(), 3});
  g.write("index", k.index);
  g.write("response", k.response);
  w.commit();
}

KeypointSet readKeypoints(const std::string& path) {
  H5Reader r(path);
  KeypointSet k;
  k.prov = readProvenance(r.root(), schema::kKeypoints);
  readHeader(r.root(), k);
  k.detector = r.root().attrString("detector");
  auto g = r.root().openGroup("keypoints");
  g.read("offsets", k.offsets);
  g.read("index", k.index);
  g.read("xyz", k.xyz);
  g.read("response", k.response);
  std::size_t m = k.index.size();
  checkOffsets(g, k.offsets, k.frames.size(), m);
  expectSize(g, "xyz", k.xyz, 3 * m);
  expectSize(g, "response", k.response, m);
  return k;
}

// ------------------------------------------------------------------ descriptors
void writeDescriptors(const std::string& path, const DescriptorSet& d) {
  H5Writer w(path);
  auto& root = w.root();
  writeProvenance(root, schema::kDescriptors, d.prov);
  writeHeader(root, d);
  root.attr("detector", d.detector);
  root.attr("feature", d.feature);
  root.attr("dim", static_cast<std::int64_t>(d.dim));
  auto f = root.openGroup(schema::kFrames);
  f.write("keypoints", d.keypoints);
  f.write("dropped", d.dropped);
  auto g = root.group("descriptors");
  g.write("offsets", d.offsets);
  g.write("values", d.values, {d.keypoint.size(), d.dim});
  g.write("keypoint", d.keypoint);
  w.commit();
}

DescriptorSet readDescriptors(const std::string& path) {
  H5Reader r(path);
  DescriptorSet d;
  d.prov = readProvenance(r.root(), schema::kDescriptors);
  readHeader(r.root(), d);
  d.detector = r.root().attrString("detector");
  d.feature = r.root().attrString("feature");
  auto dim = r.root().attrInt("dim");
  if (dim <= 0) r.root().fail("@dim", "must be positive");
  d.dim = static_cast<std::uint32_t>(dim);
  auto f = r.root().openGroup(schema::kFrames);
  f.read("keypoints", d.keypoints);
  f.read("dropped", d.dropped);
  expectSize(f, "keypoints", d.keypoints, d.frames.size());
  expectSize(f, "dropped", d.dropped, d.frames.size());
  auto g = r.root().openGroup("descriptors");
  g.read("offsets", d.offsets);
  g.read("keypoint", d.keypoint);
  std::vector<hsize_t> dims;
  g.read("values", d.values, &dims);
  if (dims.size() != 2 || dims[1] != d.dim || dims[0] != d.keypoint.size())
    g.fail("values", "shape does not match keypoint count x dim");
  checkOffsets(g, d.offsets, d.frames.size(), d.keypoint.size());
  return d;
}

// ------------------------------------------------------------------ dictionary
void writeDictionary(const std::string& path, const Dictionary& d) {
  H5Writer w(path);
  auto& root = w.root();
  writeProvenance(root, schema::kDictionary, d.prov);
  root.attr("detector", d.detector);
  root.attr("feature", d.feature);
  root.attr("k", static_cast<std::int64_t>(d.k));
  root.attr("dim", static_cast<std::int64_t>(d.dim));
  root.attr("seed", static_cast<std::int64_t>(d.seed));
  root.attr("iterations", static_cast<std::int64_t>(d.iterations));
  root.attr("samples", static_cast<std::int64_t>(d.samples));
  root.attr("inertia", d.inertia);
  root.write("centroids", d.centroids, {d.k, d.dim});
  root.write("cluster_size", d.cluster_size);
  w.commit();
}

Dictionary readDictionary(const std::string& path) {
  H5Reader r(path);
  const auto& root = r.root();
  Dictionary d;
  d.prov = readProvenance(root, schema::kDictionary);
  d.detector = root.attrString("detector");
  d.feature = root.attrString("feature");
  d.k = static_cast<std::uint32_t>(root.attrInt("k"));
  d.dim = static_cast<std::uint32_t>(root.attrInt("dim"));
  d.seed = static_cast<std::uint64_t>(root.attrInt("seed"));
  d.iterations = static_cast<std::uint64_t>(root.attrInt("iterations"));
  d.samples = static_cast<std::uint64_t>(root.attrInt("samples"));
  d.inertia = root.attrDouble("inertia");
  std::vector<hsize_t> dims;
  root.read("centroids", d.centroids, &dims);
  if (d.k == 0 || d.dim == 0 || dims.size() != 2 || dims[0] != d.k || dims[1] != d.dim)
    root.fail("centroids", "shape does not match k x dim");
  root.read("cluster_size", d.cluster_size);
  expectSize(root, "cluster_size", d.cluster_size, d.k);
  return d;
}

// ------------------------------------------------------------------ histograms
void writeHistograms(const std::string& path, const HistogramSet& h) {
  H5Writer w(path);
  auto& root = w.root();
  writeProvenance(root, schema::kHistograms, h.prov);
  writeHeader(root, h);
  root.attr("encoding", h.encoding);
  root.attr("detector", h.detector);
  root.attr("feature", h.feature);
  root.attr("dim", static_cast<std::int64_t>(h.histograms.cols));
  root.openGroup(schema::kFrames).write("descriptors", h.descriptors);
  root.write("histograms", h.histograms.data, {h.histograms.rows, h.histograms.cols});
  w.commit();
}

HistogramSet readHistograms(const std::string& path) {
  H5Reader r(path);
  const auto& root = r.root();
  HistogramSet h;
  h.prov = readProvenance(root, schema::kHistograms);
  readHeader(root, h);
  h.encoding = root.attrString("encoding");
  h.detector = root.attrString("detector");
  h.feature = root.attrString("feature");
  auto dim = root.attrInt("dim");
  std::vector<hsize_t> dims;
  root.read("histograms", h.histograms.data, &dims);
  if (dims.size() != 2 || dims[0] != h.frames.size() || static_cast<std::int64_t>(dims[1]) != dim || dim <= 0)
    root.fail("histograms", "shape does not match frames x dim");
  h.histograms.rows = dims[0];
  h.histograms.cols = dims[1];
  root.openGroup(schema::kFrames).read("descriptors", h.descriptors);
  expectSize(root, "frames/descriptors", h.descriptors, h.frames.size());
  return h;
}

// ------------------------------------------------------------------ predictions
void writePredictions(const std::string& path, const PredictionArtifact& p) {
  H5Writer w(path);
  auto& root = w.root();
  writeProvenance(root, schema::kPredictions, p.prov);
  writeHeader(root, p);
  root.attr("classifier", p.classifier);
  root.attr("score_kind", p.predictions.score_kind);
  root.write("predicted", p.predictions.label);
  root.write("scores", p.predictions.scores.data, {p.predictions.scores.rows, p.predictions.scores.cols});
  w.commit();
}

PredictionArtifact readPredictions(const std::string& path) {
  H5Reader r(path);
  const auto& root = r.root();
  PredictionArtifact p;
  p.prov = readProvenance(root, schema::kPredictions);
  readHeader(root, p);
  p.classifier = root.attrString("classifier");
  p.predictions.score_kind = root.attrString("score_kind");
  root.read("predicted", p.predictions.label);
  expectSize(root, "predicted", p.predictions.label, p.frames.size());
  for (auto l : p.predictions.label)
    if (l < 0 || l >= static_cast<int>(p.classes.size())) root.fail("predicted", "label outside the class list");
  std::vector<hsize_t> dims;
  root.read("scores", p.predictions.scores.data, &dims);
  if (dims.size() != 2 || dims[0] != p.frames.size() || dims[1] != p.classes.size())
    root.fail("scores", "shape does not match frames x classes");
  p.predictions.scores.rows = dims[0];
  p.predictions.scores.cols = dims[1];
  return p;
}

}  // namespace semloc
