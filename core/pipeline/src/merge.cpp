// merge: the frame shards of one per-frame artifact, joined in frame order.
// The shards are checked first (one header at a time), then streamed frame by
// frame through the same writer the unsharded stage uses, so the output is
// the unsharded artifact byte for byte and memory holds one frame.
#include <memory>
#include <string>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/progress.hpp"

namespace semloc {

namespace {

struct ShardRange {
  std::uint64_t begin = 0, end = 0, of = 0;
};

/// The frames a shard holds in its sequence: its "shard" record, or all of
/// them for an artifact of a whole sequence.
ShardRange shardRange(const SequenceHeader& h, const std::string& path) {
  const std::uint64_t n = h.frames.size();
  if (!h.prov.params.contains("shard")) return {0, n, n};
  const Json& s = h.prov.params["shard"];
  ShardRange r;
  try {
    r = {s.at("begin").get<std::uint64_t>(), s.at("end").get<std::uint64_t>(), s.at("of").get<std::uint64_t>()};
  } catch (const Json::exception&) {
    fail(path, "semloc_params 'shard' is not {begin, end, of}: " + s.dump());
  }
  if (r.begin > r.end || r.end > r.of || r.end - r.begin != n)
    fail(path, "semloc_params 'shard' " + s.dump() + " does not match its " + std::to_string(n) + " frames");
  return r;
}

Provenance wholeProvenance(Provenance p) {
  p.params.erase("shard");
  return p;
}

/// What every shard of one artifact shares, checked against the first shard.
/// `same` compares the kind-specific fields (detector, feature, dim, ...).
template <class Header>
void checkShard(const Header& first, const std::string& first_path, const Header& h, const std::string& path,
                std::uint64_t expected_begin, const ShardRange& r0, const ShardRange& r) {
  auto differs = [&](const std::string& what) {
    fail(path, what + " differs from the first shard's (" + first_path +
                   "): shards of one artifact come from one stage run with the same options and inputs");
  };
  if (h.prov.stage != first.prov.stage) differs("semloc_stage '" + h.prov.stage + "'");
  if (h.prov.version != first.prov.version) differs("semloc_version '" + h.prov.version + "'");
  if (wholeProvenance(h.prov).params != wholeProvenance(first.prov).params) differs("semloc_params");
  if (h.prov.inputs != first.prov.inputs) differs("semloc_inputs (the files the stage read, with their digests)");
  if (h.sequence != first.sequence) differs("sequence '" + h.sequence + "'");
  if (h.classes.code != first.classes.code || h.classes.name != first.classes.name) differs("class list");
  if (r.of != r0.of) differs("sequence length " + std::to_string(r.of));
  if (r.begin != expected_begin)
    fail(path, "holds frames [" + std::to_string(r.begin) + ", " + std::to_string(r.end) + ") but the shards before it end at " +
                   std::to_string(expected_begin) + ": give every shard once, in frame order");
}

template <class Reader, class Header, class Same, class Copy, class Writer>
StageTotals mergeWith(const std::vector<std::string>& shards, const std::string& out, const StreamOptions& so,
                      Same same, std::unique_ptr<Writer> (*make)(const std::string&, const Header&), Copy copy) {
  // 1. headers, one shard at a time: the same run, contiguous, [0, N) covered
  Header whole;
  ShardRange r0;
  std::uint64_t next = 0;
  for (std::size_t i = 0; i < shards.size(); ++i) {
    Reader r(shards[i]);
    const Header& h = r.header();
    const ShardRange range = shardRange(h, shards[i]);
    if (i == 0) {
      whole = h;
      r0 = range;
      whole.frames = {};
    }
    checkShard(i == 0 ? h : whole, shards[0], h, shards[i], next, r0, range);
    if (i > 0) same(whole, h, shards[i]);
    if (h.prov.version != SEMLOC_VERSION)
      fail(shards[i], "written by semloc " + h.prov.version + ", this merge is semloc " + SEMLOC_VERSION +
                          ": rerun the shards with this version");
    for (std::size_t f = 0; f < h.frames.size(); ++f) {
      whole.frames.id.push_back(h.frames.id[f]);
      whole.frames.cloud.push_back(h.frames.cloud[f]);
      whole.frames.label.push_back(h.frames.label[f]);
    }
    next = range.end;
  }
  if (next != r0.of)
    fail(shards.back(), "the shards end at frame " + std::to_string(next) + " of " + std::to_string(r0.of) +
                            ": shards [" + std::to_string(next) + ", " + std::to_string(r0.of) + ") are missing");
  whole.prov = wholeProvenance(whole.prov);
  // 2. the frames, streamed in order through the unsharded stage's writer
  auto writer = make(out, whole);
  StageTotals t;
  Progress progress(so.progress, whole.frames.size());
  for (const auto& path : shards) {
    Reader r(path);
    for (std::size_t f = 0; f < r.header().frames.size(); ++f) {
      copy(r, f, *writer, t);
      progress.advance();
    }
  }
  writer->commit();
  t.frames = whole.frames.size();
  t.seconds = progress.seconds();
  progress.finish();
  return t;
}

void sameField(const std::string& a, const std::string& b, const std::string& what, const std::string& path,
               const std::string& first_path) {
  if (a != b)
    fail(path, what + " '" + b + "' differs from the first shard's '" + a + "' (" + first_path +
                   "): shards of one artifact come from one stage run");
}

}  // namespace

StageTotals mergeShards(const std::vector<std::string>& shards, const std::string& out, const StreamOptions& so) {
  if (shards.empty()) throw Error("merge needs at least one shard");
  const std::string kind = artifactKind(shards[0]);
  for (const auto& s : shards)
    if (auto k = artifactKind(s); k != kind)
      fail(s, "is a '" + k + "' artifact, the first shard (" + shards[0] + ") a '" + kind + "' one");
  const std::string& p0 = shards[0];
  if (kind == schema::kKeypoints) {
    return mergeWith<KeypointReader, KeypointSet>(
        shards, out, so,
        [&](const KeypointSet& w, const KeypointSet& h, const std::string& p) {
          sameField(w.detector, h.detector, "detector", p, p0);
        },
        +[](const std::string& o, const KeypointSet& h) { return std::make_unique<KeypointWriter>(o, h, h.detector); },
        [](const KeypointReader& r, std::size_t f, KeypointWriter& w, StageTotals& t) {
          std::vector<float> xyz, response;
          std::vector<std::int64_t> index;
          r.frame(f, xyz, index, response);
          w.append(xyz, index, response);
          t.keypoints += index.size();
        });
  }
  if (kind == schema::kDescriptors) {
    return mergeWith<DescriptorReader, DescriptorHeader>(
        shards, out, so,
        [&](const DescriptorHeader& w, const DescriptorHeader& h, const std::string& p) {
          sameField(w.detector, h.detector, "detector", p, p0);
          sameField(w.feature, h.feature, "feature", p, p0);
          sameField(w.recipe, h.recipe, "recipe", p, p0);
          sameField(std::to_string(w.dim), std::to_string(h.dim), "dim", p, p0);
        },
        +[](const std::string& o, const DescriptorHeader& h) { return std::make_unique<DescriptorWriter>(o, h); },
        [](const DescriptorReader& r, std::size_t f, DescriptorWriter& w, StageTotals& t) {
          std::vector<float> values;
          std::vector<std::int64_t> keypoint;
          r.read(f, f + 1, values, &keypoint);
          w.append(values, keypoint, r.header().keypoints[f], r.header().dropped[f]);
          t.keypoints += r.header().keypoints[f];
          t.descriptors += keypoint.size();
          t.dropped += r.header().dropped[f];
        });
  }
  if (kind == schema::kHistograms) {
    return mergeWith<HistogramReader, HistogramSet>(
        shards, out, so,
        [&](const HistogramSet& w, const HistogramSet& h, const std::string& p) {
          sameField(w.encoding, h.encoding, "encoding", p, p0);
          sameField(w.detector, h.detector, "detector", p, p0);
          sameField(w.feature, h.feature, "feature", p, p0);
          sameField(w.codebook, h.codebook, "codebook", p, p0);
          sameField(w.recipe, h.recipe, "recipe", p, p0);
          sameField(std::to_string(w.histograms.cols), std::to_string(h.histograms.cols), "dim", p, p0);
        },
        +[](const std::string& o, const HistogramSet& h) { return std::make_unique<HistogramWriter>(o, h); },
        [](const HistogramReader& r, std::size_t f, HistogramWriter& w, StageTotals& t) {
          const Matrix row = r.rows(f, f + 1);
          const std::uint64_t d = r.header().descriptors[f];
          w.append(row.data.data(), d);
          t.descriptors += d;
          t.empty_frames += d == 0;
        });
  }
  fail(p0, "is a '" + kind + "' artifact: merge joins shards of keypoints, descriptors or histograms");
}

}  // namespace semloc
