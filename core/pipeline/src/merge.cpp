// merge: the frame shards of one per-frame artifact, joined in frame order.
// The shards are checked first (one header at a time), then streamed, in
// blocks of frames of at most kBlockBytes, through the same writer the
// unsharded stage uses, so the output is the unsharded artifact byte for byte
// and memory holds one block.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/progress.hpp"
#include "semloc/records.hpp"

namespace semloc {

namespace {

/// The frames a shard holds in its sequence: its "shard" record, or all of
/// them for an artifact of a whole sequence.
ShardRange shardRange(const SequenceHeader& h, const std::string& path) {
  const std::uint64_t n = h.frames.size();
  if (!h.prov.params.contains("shard")) return {0, n, n};
  const Json& s = h.prov.params["shard"];
  const ShardRange r = ShardRange::fromJson(s, path);
  if (r.end - r.begin != n)
    fail(path, "semloc_params 'shard' " + s.dump() + " does not match its " + std::to_string(n) + " frames");
  return r;
}

/// Reading one frame at a time would decompress a chunk once per frame it
/// holds (measured: merging 1.1 M keypoints took 2.0 s against detect's 0.6 s
/// for computing and writing them); shards are read in blocks of frames of at
/// most this many bytes (at least one frame), then appended frame by frame.
constexpr std::size_t kBlockBytes = 32u << 20;

/// fn(a, b) for consecutive blocks [a, b) of the frames of CSR `offsets`.
template <class Fn>
void forBlocks(const std::vector<std::uint64_t>& offsets, std::size_t row_bytes, Progress& progress, Fn fn) {
  const std::size_t n = offsets.empty() ? 0 : offsets.size() - 1;
  const std::uint64_t max_rows = std::max<std::uint64_t>(1, kBlockBytes / std::max<std::size_t>(1, row_bytes));
  for (std::size_t a = 0; a < n;) {
    std::size_t b = a + 1;
    while (b < n && offsets[b + 1] - offsets[a] <= max_rows) ++b;
    fn(a, b);
    progress.advance(b - a);
    a = b;
  }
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
    checkShard(whole, shards[0], h, shards[i], next, r0, range);
    same(whole, h, shards[i]);
    // every shard from this semloc version, so that the merged file is what
    // this version's unsharded stage writes (and the shards agree on it)
    if (h.prov.version != SEMLOC_VERSION)
      fail(shards[i], "written by semloc " + h.prov.version + ", this merge is semloc " + SEMLOC_VERSION +
                          ": rerun the shards with this version");
    for (std::size_t f = 0; f < h.frames.size(); ++f) whole.frames.append(h.frames, f);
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
    copy(r, *writer, t, progress);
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
        [](const KeypointReader& r, KeypointWriter& w, StageTotals& t, Progress& progress) {
          const auto& off = r.header().offsets;
          forBlocks(off, 3 * sizeof(float) + sizeof(std::int64_t) + sizeof(float), progress, [&](std::size_t a, std::size_t b) {
            std::vector<float> xyz, response;
            std::vector<std::int64_t> index;
            r.frames(a, b, xyz, index, response);
            for (std::size_t f = a; f < b; ++f) {
              const std::size_t r0 = off[f] - off[a], r1 = off[f + 1] - off[a];
              w.append(std::vector<float>(xyz.begin() + 3 * r0, xyz.begin() + 3 * r1),
                       std::vector<std::int64_t>(index.begin() + r0, index.begin() + r1),
                       std::vector<float>(response.begin() + r0, response.begin() + r1));
            }
            t.keypoints += index.size();
          });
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
        [](const DescriptorReader& r, DescriptorWriter& w, StageTotals& t, Progress& progress) {
          const auto& h = r.header();
          const std::size_t dim = h.dim;
          forBlocks(h.offsets, dim * sizeof(float) + sizeof(std::int64_t), progress, [&](std::size_t a, std::size_t b) {
            std::vector<float> values;
            std::vector<std::int64_t> keypoint;
            r.read(a, b, values, &keypoint);
            for (std::size_t f = a; f < b; ++f) {
              const std::size_t r0 = h.offsets[f] - h.offsets[a], r1 = h.offsets[f + 1] - h.offsets[a];
              w.append(std::vector<float>(values.begin() + dim * r0, values.begin() + dim * r1),
                       std::vector<std::int64_t>(keypoint.begin() + r0, keypoint.begin() + r1), h.keypoints[f],
                       h.dropped[f]);
              t.keypoints += h.keypoints[f];
              t.dropped += h.dropped[f];
            }
            t.descriptors += keypoint.size();
          });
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
        [](const HistogramReader& r, HistogramWriter& w, StageTotals& t, Progress& progress) {
          const auto& h = r.header();
          std::vector<std::uint64_t> rows(h.frames.size() + 1);  // one row per frame
          for (std::size_t f = 0; f < rows.size(); ++f) rows[f] = f;
          forBlocks(rows, h.histograms.cols * sizeof(float), progress, [&](std::size_t a, std::size_t b) {
            const Matrix m = r.rows(a, b);
            for (std::size_t f = a; f < b; ++f) {
              w.append(m.row(f - a), h.descriptors[f]);
              t.descriptors += h.descriptors[f];
              t.empty_frames += h.descriptors[f] == 0;
            }
          });
        });
  }
  fail(p0, "is a '" + kind + "' artifact: merge joins shards of keypoints, descriptors or histograms");
}

}  // namespace semloc
