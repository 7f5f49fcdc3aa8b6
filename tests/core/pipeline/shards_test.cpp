// core/pipeline: frame shards. FrameSelection's parsing and partition, and
// merge: detect, describe (local and global) and encode on shards of real Kinect
// frames, merged, give the whole run's artifacts byte for byte; shards that
// do not tile the sequence, or come from different runs, are refused naming
// the file, and nothing is written.
#include <gtest/gtest.h>

#include <filesystem>

#include "semloc/error.hpp"
#include "semloc/normals.hpp"
#include "semloc/pipeline.hpp"
#include "test_support.hpp"

using namespace semloc;
namespace fs = std::filesystem;

namespace {

FrameSelection shard(std::uint64_t i, std::uint64_t n) { return FrameSelection::parse(std::to_string(i) + "/" + std::to_string(n), true); }
FrameSelection range(std::uint64_t a, std::uint64_t b) { return FrameSelection::parse(std::to_string(a) + ":" + std::to_string(b), false); }

/// A manifest of the first `n` real Kinect frames as one sequence "s".
Manifest kinectManifest(const semloc::test::TempDir& d, std::size_t n) {
  auto frames = semloc::test::kinectFrames();
  std::string list;
  for (std::size_t i = 0; i < n; ++i)
    list += std::string(i ? "," : "") + R"({"id":"f)" + std::to_string(i) + R"(","cloud":")" + frames[i] +
            R"(","label":")" + (i % 2 ? "PO" : "CR") + R"("})";
  semloc::test::writeText(d / "m.json", R"({"classes":[{"code":"CR"},{"code":"PO"}],"sequences":{"s":[)" + list + "]}}");
  return loadManifest(d / "m.json");
}

StreamOptions with(const FrameSelection& f) {
  StreamOptions so;
  so.frames = f;
  return so;
}

std::string errorOf(const std::vector<std::string>& shards, const std::string& out) {
  try {
    mergeShards(shards, out);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FrameSelection, ParsesRangesAndShardsAndRefusesTheRest) {
  EXPECT_EQ(range(2, 7).resolve(10, "f"), (std::pair<std::size_t, std::size_t>{2, 7}));
  EXPECT_EQ(range(4, 4).resolve(10, "f"), (std::pair<std::size_t, std::size_t>{4, 4}));
  EXPECT_EQ(shard(0, 1).resolve(10, "f"), (std::pair<std::size_t, std::size_t>{0, 10}));
  EXPECT_EQ(shard(3, 4).resolve(10, "f"), (std::pair<std::size_t, std::size_t>{7, 10}));
  EXPECT_EQ(FrameSelection{}.resolve(10, "f"), (std::pair<std::size_t, std::size_t>{0, 10}));
  EXPECT_EQ(shard(3, 4).str(), "3/4");
  EXPECT_EQ(range(2, 7).str(), "2:7");
  for (const char* bad : {"4/4", "1/0", "-1/3", "1/3/4", "01/3", "1", "", "x/2", "1/ 2"})
    EXPECT_THROW(FrameSelection::parse(bad, true), Error) << bad;
  for (const char* bad : {"3:2", "a:b", "05:6", "1", ":3", "1:2:3", "0x1:2"})
    EXPECT_THROW(FrameSelection::parse(bad, false), Error) << bad;
  try {
    range(5, 11).resolve(10, "seq.json");
    ADD_FAILURE() << "no error for a range past the end";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("seq.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("10 frames"), std::string::npos) << e.what();
  }
}

TEST(FrameSelection, ShardsTileEverySequenceInNearEqualContiguousPieces) {
  for (std::size_t n : {0u, 1u, 2u, 5u, 7u, 100u, 4579u})
    for (std::uint64_t k = 1; k <= 9; ++k) {
      std::size_t next = 0, lo = n, hi = 0;
      for (std::uint64_t i = 0; i < k; ++i) {
        auto [b, e] = shard(i, k).resolve(n, "f");
        ASSERT_EQ(b, next) << n << " frames, shard " << i << "/" << k;
        ASSERT_LE(b, e);
        lo = std::min(lo, e - b);
        hi = std::max(hi, e - b);
        next = e;
      }
      EXPECT_EQ(next, n) << n << " frames in " << k << " shards";
      EXPECT_LE(hi - lo, 1u) << n << " frames in " << k << " shards";
    }
}

TEST(Merge, ShardsOfRealFramesMergeIntoTheWholeRunByteForByte) {
  semloc::test::TempDir d("shards");
  auto m = kinectManifest(d, 5);
  auto det = resolveParams(DetectorRegistry::instance().get("us").params, {"radius=0.08"}, "us");
  auto feat = resolveParams(FeatureRegistry::instance().get("fpfh").params, {}, "fpfh");
  auto normals = resolveParams(normalParamSpecs(), {}, "normals");
  Provenance pk{"detect", {{"detector", "us"}, {"detector_params", det.json()}}}, pd{"describe", {{"feature", "fpfh"}}};
  detectSequence(m, "s", "us", det, pk, d / "k.h5");
  describeKeypoints(d / "k.h5", m.camera, "fpfh", feat, normals, pd, d / "d.h5");
  // three shards of unequal size, and a split by ranges with an empty piece
  const std::vector<std::vector<FrameSelection>> splits = {
      {shard(0, 3), shard(1, 3), shard(2, 3)}, {range(0, 2), range(2, 2), range(2, 5)}};
  for (std::size_t s = 0; s < splits.size(); ++s) {
    std::vector<std::string> ks, ds;
    for (std::size_t i = 0; i < splits[s].size(); ++i) {
      const std::string tag = std::to_string(s) + "-" + std::to_string(i);
      ks.push_back(d / ("k" + tag + ".h5"));
      ds.push_back(d / ("d" + tag + ".h5"));
      detectSequence(m, "s", "us", det, pk, ks.back(), with(splits[s][i]));
      // describe shard i reads the whole keypoints file, as Makefile.pipeline does
      describeKeypoints(d / "k.h5", m.camera, "fpfh", feat, normals, pd, ds.back(), with(splits[s][i]));
    }
    auto part = readKeypoints(ks[0]);
    EXPECT_EQ(part.frames.size(), s == 0 ? 1u : 2u);
    EXPECT_TRUE(part.prov.params.contains("shard")) << part.prov.params.dump();
    auto tk = mergeShards(ks, d / ("km" + std::to_string(s) + ".h5"));
    auto td = mergeShards(ds, d / ("dm" + std::to_string(s) + ".h5"));
    EXPECT_EQ(tk.frames, 5u);
    EXPECT_EQ(td.frames, 5u);
    EXPECT_GT(td.descriptors, 100u);
    EXPECT_TRUE(semloc::test::sameBytes(d / "k.h5", d / ("km" + std::to_string(s) + ".h5"))) << "keypoints, split " << s;
    EXPECT_TRUE(semloc::test::sameBytes(d / "d.h5", d / ("dm" + std::to_string(s) + ".h5"))) << "descriptors, split " << s;
  }
  // encode: shards of the histograms merge into the whole run's too
  {
    KMeansOptions ko;
    ko.k = 8;
    ko.seed = 3;
    const Dictionary dict = buildDictionary(d / "d.h5", ko, Provenance{"cluster", {}});
    Provenance pe{"encode", Json::object()};
    encodeHistograms(d / "d.h5", dict, pe, d / "h.h5");
    std::vector<std::string> hs;
    for (std::uint64_t i = 0; i < 2; ++i) {
      hs.push_back(d / ("h" + std::to_string(i) + ".h5"));
      encodeHistograms(d / "d.h5", dict, pe, hs.back(), with(shard(i, 2)));
    }
    mergeShards(hs, d / "hm.h5");
    EXPECT_TRUE(semloc::test::sameBytes(d / "h.h5", d / "hm.h5")) << "bow histograms";
  }
  // a whole file is a shard of one
  mergeShards({d / "d.h5"}, d / "d1.h5");
  EXPECT_TRUE(semloc::test::sameBytes(d / "d.h5", d / "d1.h5"));

  // refusals: each names the offending shard, and nothing is written
  const std::string out = d / "bad.h5";
  auto refused = [&](const std::vector<std::string>& shards, const std::string& file, const std::string& what) {
    SCOPED_TRACE(what);
    const std::string e = errorOf(shards, out);
    EXPECT_NE(e.find(file), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
    EXPECT_FALSE(fs::exists(out));
  };
  const std::string k0 = d / "k0-0.h5", k1 = d / "k0-1.h5", k2 = d / "k0-2.h5";
  refused({k0, k2}, k2, "end at 1");                  // a shard missing in the middle
  refused({k0, k1}, k1, "are missing");               // the last one missing
  refused({k1, k0, k2}, k1, "end at 0");              // out of order
  refused({k0, k0, k1, k2}, k0, "end at 1");          // one twice
  refused({k0, d / "d0-1.h5"}, d / "d0-1.h5", "'descriptors' artifact");
  refused({d / "k.h5", k1}, k1, "end at 5");          // the whole and a shard
  // shards of another run (another radius) are not the same artifact's
  auto det2 = resolveParams(DetectorRegistry::instance().get("us").params, {"radius=0.09"}, "us");
  Provenance pk2{"detect", {{"detector", "us"}, {"detector_params", det2.json()}}};
  detectSequence(m, "s", "us", det2, pk2, d / "other1.h5", with(shard(1, 3)));
  refused({k0, d / "other1.h5", k2}, d / "other1.h5", "semloc_params differs");
}

TEST(Merge, GlobalFeatureShardsMergeIntoTheWholeRunByteForByte) {
  semloc::test::TempDir d("shards-global");
  auto m = kinectManifest(d, 3);
  auto feat = resolveParams(FeatureRegistry::instance().get("esf").params, {}, "esf");
  auto normals = resolveParams(normalParamSpecs(), {}, "normals");
  Provenance p{"describe", {{"feature", "esf"}}};
  describeGlobal(m, "s", "esf", feat, normals, p, d / "h.h5");
  std::vector<std::string> parts;
  for (std::uint64_t i = 0; i < 2; ++i) {
    parts.push_back(d / ("h" + std::to_string(i) + ".h5"));
    describeGlobal(m, "s", "esf", feat, normals, p, parts.back(), with(shard(i, 2)));
  }
  auto t = mergeShards(parts, d / "hm.h5");
  EXPECT_EQ(t.frames, 3u);
  EXPECT_TRUE(semloc::test::sameBytes(d / "h.h5", d / "hm.h5"));
}
