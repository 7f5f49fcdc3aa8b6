#include "semloc/pipeline.hpp"

#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>

#include "semloc/error.hpp"
#include "semloc/normals.hpp"
#include "semloc/plugins.hpp"
#include "semloc/stage.hpp"

namespace semloc {

namespace {

/// Runs fn(i) for every frame; the first error (lowest frame index) is rethrown.
template <class Fn>
void forEachFrame(std::size_t n, Fn&& fn) {
  std::mutex mu;
  std::optional<std::pair<std::size_t, std::string>> first_error;
  parallelFor(n, [&](std::size_t i) {
    try {
      fn(i);
    } catch (const std::exception& e) {
      std::lock_guard lock(mu);
      if (!first_error || i < first_error->first) first_error = {i, e.what()};
    }
  });
  if (first_error) throw Error(first_error->second);
}

void copyHeader(const SequenceHeader& from, SequenceHeader& to) {
  to.sequence = from.sequence;
  to.classes = from.classes;
  to.frames = from.frames;
}

}  // namespace

KeypointSet detectSequence(const Manifest& m, const std::string& sequence, const std::string& detector,
                           const Params& params, Provenance prov) {
  const auto& info = DetectorRegistry::instance().get(detector);
  KeypointSet out;
  out.prov = std::move(prov);
  out.sequence = sequence;
  out.classes = m.classes;
  out.frames = m.frameTable(sequence);
  out.detector = detector;
  const std::size_t n = out.frames.size();
  info.make(params)->prepare();  // lazy static tables (RangeImage) before any parallel region
  std::vector<KeypointList> per(n);
  forEachFrame(n, [&](std::size_t i) {
    auto frame = loadFrame(out.frames.cloud[i], m.camera);
    auto det = info.make(params);
    per[i] = det->detect(frame);
    if (per[i].xyz.size() != 3 * per[i].size() || per[i].response.size() != per[i].size())
      fail(frame.path, "detector " + detector + " returned inconsistent keypoint arrays");
  });
  out.offsets.assign(1, 0);
  for (const auto& k : per) {
    out.xyz.insert(out.xyz.end(), k.xyz.begin(), k.xyz.end());
    out.index.insert(out.index.end(), k.index.begin(), k.index.end());
    out.response.insert(out.response.end(), k.response.begin(), k.response.end());
    out.offsets.push_back(out.index.size());
  }
  return out;
}

namespace {

FrameCloud loadForFeature(const std::string& path, const Camera& camera, const Feature& f,
                          const std::string& feature) {
  auto frame = loadFrame(path, camera);
  if (f.needsColor() && !frame.has_color)
    fail(path, "feature " + feature + " needs colour but the cloud has no rgb/rgba field");
  return frame;
}

void checkOutput(const FeatureOutput& o, int dim, const std::string& path, const std::string& feature,
                 std::size_t nkp) {
  if (o.values.size() != o.keypoint.size() * static_cast<std::size_t>(dim))
    fail(path, "feature " + feature + " returned " + std::to_string(o.values.size()) + " values for " +
                   std::to_string(o.keypoint.size()) + " descriptors of dimension " + std::to_string(dim));
  for (float v : o.values)
    if (!std::isfinite(v)) fail(path, "feature " + feature + " returned a non-finite value");
  for (auto k : o.keypoint)
    if (k < -1 || k >= static_cast<std::int64_t>(nkp)) fail(path, "feature " + feature + " returned a bad keypoint index");
}

}  // namespace

DescriptorSet describeKeypoints(const KeypointSet& kp, const Camera& camera, const std::string& feature,
                                const Params& params, const Params& normal_params, Provenance prov) {
  const auto& info = FeatureRegistry::instance().get(feature);
  auto proto = info.make(params);
  if (proto->isGlobal()) throw Error("feature " + feature + " is global: describe it from the manifest, not keypoints");
  proto->prepare();
  const int dim = proto->dim();
  DescriptorSet out;
  copyHeader(kp, out);
  out.prov = std::move(prov);
  out.detector = kp.detector;
  out.feature = feature;
  out.dim = static_cast<std::uint32_t>(dim);
  const std::size_t n = kp.frames.size();
  std::vector<FeatureOutput> per(n);
  forEachFrame(n, [&](std::size_t i) {
    auto f = info.make(params);
    auto frame = loadForFeature(kp.frames.cloud[i], camera, *f, feature);
    KeypointList k;
    for (auto j = kp.offsets[i]; j < kp.offsets[i + 1]; ++j) {
      k.xyz.insert(k.xyz.end(), kp.xyz.begin() + 3 * j, kp.xyz.begin() + 3 * j + 3);
      k.index.push_back(kp.index[j]);
      k.response.push_back(kp.response[j]);
    }
    for (auto idx : k.index)
      if (idx >= static_cast<std::int64_t>(frame.cloud->size()))
        fail(frame.path, "keypoint index beyond the cloud: the keypoints do not belong to this cloud");
    if (k.size() == 0) return;  // empty, not missing
    auto normals = f->needsNormals() ? computeNormals(frame, normal_params) : std::make_shared<Normals>();
    per[i] = f->compute(FeatureInput{frame, *normals, k});
    checkOutput(per[i], dim, frame.path, feature, k.size());
  });
  out.offsets.assign(1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    out.values.insert(out.values.end(), per[i].values.begin(), per[i].values.end());
    out.keypoint.insert(out.keypoint.end(), per[i].keypoint.begin(), per[i].keypoint.end());
    out.offsets.push_back(out.keypoint.size());
    out.keypoints.push_back(kp.offsets[i + 1] - kp.offsets[i]);
    out.dropped.push_back(per[i].dropped);
  }
  return out;
}

HistogramSet describeGlobal(const Manifest& m, const std::string& sequence, const std::string& feature,
                            const Params& params, const Params& normal_params, Provenance prov) {
  const auto& info = FeatureRegistry::instance().get(feature);
  auto proto = info.make(params);
  if (!proto->isGlobal()) throw Error("feature " + feature + " is local: run detect first and describe the keypoints");
  proto->prepare();
  const int dim = proto->dim();
  HistogramSet out;
  out.prov = std::move(prov);
  out.sequence = sequence;
  out.classes = m.classes;
  out.frames = m.frameTable(sequence);
  out.encoding = "global";
  out.detector = "none";
  out.feature = feature;
  const std::size_t n = out.frames.size();
  out.histograms.rows = n;
  out.histograms.cols = static_cast<std::size_t>(dim);
  out.histograms.data.assign(n * dim, 0.f);
  out.descriptors.assign(n, 0);
  forEachFrame(n, [&](std::size_t i) {
    auto f = info.make(params);
    auto frame = loadForFeature(out.frames.cloud[i], m.camera, *f, feature);
    auto normals = f->needsNormals() ? computeNormals(frame, normal_params) : std::make_shared<Normals>();
    KeypointList none;
    auto o = f->compute(FeatureInput{frame, *normals, none});
    checkOutput(o, dim, frame.path, feature, 0);
    if (o.keypoint.size() > 1) fail(frame.path, "global feature " + feature + " gave several descriptors");
    if (o.keypoint.size() == 1) {
      std::copy(o.values.begin(), o.values.end(), out.histograms.row(i));
      out.descriptors[i] = 1;
    }
  });
  return out;
}

Dictionary buildDictionary(const DescriptorSet& d, const KMeansOptions& o, Provenance prov) {
  Dictionary dict;
  dict.prov = std::move(prov);
  dict.detector = d.detector;
  dict.feature = d.feature;
  dict.dim = d.dim;
  dict.k = o.k;
  dict.seed = o.seed;
  auto r = kmeans(d.values.data(), d.count(), d.dim, o);
  dict.centroids = std::move(r.centroids);
  dict.cluster_size = std::move(r.cluster_size);
  dict.iterations = r.iterations;
  dict.inertia = r.inertia;
  dict.samples = r.samples;
  return dict;
}

HistogramSet encodeHistograms(const DescriptorSet& d, const Dictionary& dict, Provenance prov) {
  if (d.dim != dict.dim || d.feature != dict.feature)
    throw Error("descriptors (" + d.feature + ", dim " + std::to_string(d.dim) + ") do not match the dictionary (" +
                dict.feature + ", dim " + std::to_string(dict.dim) + ")");
  HistogramSet h;
  copyHeader(d, h);
  h.prov = std::move(prov);
  h.encoding = "bow";
  h.detector = d.detector;
  h.feature = d.feature;
  const std::size_t n = d.frames.size(), k = dict.k;
  h.histograms.rows = n;
  h.histograms.cols = k;
  h.histograms.data.assign(n * k, 0.f);
  h.descriptors.assign(n, 0);
  parallelFor(n, [&](std::size_t i) {
    std::vector<std::uint64_t> count(k, 0);
    for (auto j = d.offsets[i]; j < d.offsets[i + 1]; ++j)
      ++count[nearestCentroid(d.values.data() + j * d.dim, dict.centroids.data(), k, d.dim)];
    std::uint64_t total = d.offsets[i + 1] - d.offsets[i];
    h.descriptors[i] = total;
    if (total == 0) return;
    float* row = h.histograms.row(i);
    for (std::size_t c = 0; c < k; ++c) row[c] = static_cast<float>(double(count[c]) / double(total));
  });
  return h;
}

}  // namespace semloc
