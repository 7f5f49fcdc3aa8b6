// HDF5 round trip of every per-frame artifact and the dictionary; the readers'
// checks; atomic writing.
#include "semloc/schema.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "test_support.hpp"

using namespace semloc;
using semloc::test::TempDir;

namespace {

void fillHeader(SequenceHeader& h, const std::string& stage) {
  h.prov.stage = stage;
  h.prov.params = {{"radius", 0.03}, {"name", "x"}};
  h.prov.inputs = Json::array({{{"path", "m.json"}, {"xxh3_64", "0123456789abcdef"}}});
  h.sequence = "train";
  h.classes.code = {"CR", "TO"};
  h.classes.name = {"Corridor", "Toilet"};
  h.frames.id = {"f0", "f1", "f2"};
  h.frames.cloud = {"a.pcd", "b.pcd", "c.pcd"};
  h.frames.label = {0, 1, -1};
}

void expectHeader(const SequenceHeader& a, const SequenceHeader& b) {
  EXPECT_EQ(a.prov.stage, b.prov.stage);
  EXPECT_EQ(a.prov.params, b.prov.params);
  EXPECT_EQ(a.prov.inputs, b.prov.inputs);
  EXPECT_EQ(b.prov.version, SEMLOC_VERSION);
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.classes.code, b.classes.code);
  EXPECT_EQ(a.classes.name, b.classes.name);
  EXPECT_EQ(a.frames.id, b.frames.id);
  EXPECT_EQ(a.frames.cloud, b.frames.cloud);
  EXPECT_EQ(a.frames.label, b.frames.label);
}

KeypointSet sampleKeypoints() {
  KeypointSet k;
  fillHeader(k, "detect");
  k.detector = "us";
  k.offsets = {0, 2, 2, 3};  // frame 1 has none: empty, not missing
  k.xyz = {0, 0, 1, 1, 2, 3, 4, 5, 6};
  k.index = {10, 20, -1};
  k.response = {0.5f, 0.25f, 0.f};
  return k;
}

}  // namespace

TEST(Schema, KeypointsRoundTrip) {
  TempDir d("schema");
  auto k = sampleKeypoints();
  writeKeypoints(d / "kp.h5", k);
  auto r = readKeypoints(d / "kp.h5");
  expectHeader(k, r);
  EXPECT_EQ(r.detector, "us");
  EXPECT_EQ(r.offsets, k.offsets);
  EXPECT_EQ(r.xyz, k.xyz);
  EXPECT_EQ(r.index, k.index);
  EXPECT_EQ(r.response, k.response);
  EXPECT_EQ(artifactKind(d / "kp.h5"), "keypoints");
}

TEST(Schema, DescriptorsDictionaryHistogramsPredictionsRoundTrip) {
  TempDir d("schema");
  DescriptorSet ds;
  fillHeader(ds, "describe");
  ds.detector = "us";
  ds.feature = "fpfh";
  ds.dim = 2;
  ds.offsets = {0, 1, 1, 3};
  ds.values = {1, 2, 3, 4, 5, 6};
  ds.keypoint = {0, 0, 1};
  ds.keypoints = {2, 0, 3};
  ds.dropped = {1, 0, 1};
  writeDescriptors(d / "d.h5", ds);
  auto rd = readDescriptors(d / "d.h5");
  expectHeader(ds, rd);
  EXPECT_EQ(rd.values, ds.values);
  EXPECT_EQ(rd.keypoint, ds.keypoint);
  EXPECT_EQ(rd.keypoints, ds.keypoints);
  EXPECT_EQ(rd.dropped, ds.dropped);
  EXPECT_EQ(rd.dim, 2u);

  Dictionary dict;
  dict.prov.stage = "cluster";
  dict.detector = "us";
  dict.feature = "fpfh";
  dict.dim = 2;
  dict.k = 3;
  dict.centroids = {1, 2, 3, 4, 5, 6};
  dict.cluster_size = {4, 5, 6};
  dict.seed = 9;
  dict.iterations = 12;
  dict.samples = 15;
  dict.inertia = 1.25;
  writeDictionary(d / "dict.h5", dict);
  auto rdict = readDictionary(d / "dict.h5");
  EXPECT_EQ(rdict.centroids, dict.centroids);
  EXPECT_EQ(rdict.cluster_size, dict.cluster_size);
  EXPECT_EQ(rdict.seed, 9u);
  EXPECT_EQ(rdict.iterations, 12u);
  EXPECT_EQ(rdict.samples, 15u);
  EXPECT_DOUBLE_EQ(rdict.inertia, 1.25);

  HistogramSet h;
  fillHeader(h, "encode");
  h.encoding = "bow";
  h.detector = "us";
  h.feature = "fpfh";
  h.histograms.rows = 3;
  h.histograms.cols = 2;
  h.histograms.data = {0.5f, 0.5f, 0, 0, 1, 0};
  h.descriptors = {2, 0, 1};
  writeHistograms(d / "h.h5", h);
  auto rh = readHistograms(d / "h.h5");
  expectHeader(h, rh);
  EXPECT_EQ(rh.histograms.data, h.histograms.data);
  EXPECT_EQ(rh.histograms.rows, 3u);
  EXPECT_EQ(rh.histograms.cols, 2u);
  EXPECT_EQ(rh.descriptors, h.descriptors);
  EXPECT_EQ(rh.encoding, "bow");

  PredictionArtifact p;
  fillHeader(p, "classify");
  p.classifier = "knn";
  p.predictions.label = {0, 1, 1};
  p.predictions.score_kind = "votes";
  p.predictions.scores.rows = 3;
  p.predictions.scores.cols = 2;
  p.predictions.scores.data = {1, 0, 0, 1, 0.25f, 0.75f};
  writePredictions(d / "p.h5", p);
  auto rp = readPredictions(d / "p.h5");
  expectHeader(p, rp);
  EXPECT_EQ(rp.predictions.label, p.predictions.label);
  EXPECT_EQ(rp.predictions.scores.data, p.predictions.scores.data);
  EXPECT_EQ(rp.predictions.score_kind, "votes");
  EXPECT_EQ(rp.classifier, "knn");
}

TEST(Schema, EqualContentGivesIdenticalBytes) {
  TempDir d("schema");
  auto k = sampleKeypoints();
  writeKeypoints(d / "a.h5", k);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // HDF5 timestamps have 1 s resolution
  writeKeypoints(d / "b.h5", k);
  EXPECT_TRUE(semloc::test::sameBytes(d / "a.h5", d / "b.h5"));
}

TEST(Schema, ReadersRejectWrongKindAndBrokenFiles) {
  TempDir d("schema");
  writeKeypoints(d / "kp.h5", sampleKeypoints());
  try {
    readDescriptors(d / "kp.h5");
    FAIL();
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find(d / "kp.h5"), std::string::npos);
    EXPECT_NE(msg.find("is a 'keypoints' artifact, expected 'descriptors'"), std::string::npos) << msg;
  }
  semloc::test::writeText(d / "junk.h5", "not hdf5 at all");
  EXPECT_THROW(readKeypoints(d / "junk.h5"), Error);
  EXPECT_THROW(readKeypoints(d / "missing.h5"), Error);

  // the writer refuses inconsistent CSR offsets...
  auto k = sampleKeypoints();
  k.offsets = {0, 2, 1, 3};
  EXPECT_THROW(writeKeypoints(d / "never.h5", k), Error);
  EXPECT_FALSE(semloc::test::fs::exists(d / "never.h5"));
  // ...and the reader catches them in a file written by someone else
  {
    H5Writer w(d / "bad.h5");
    writeProvenance(w.root(), schema::kKeypoints, k.prov);
    writeHeader(w.root(), k);
    w.root().attr("detector", k.detector);
    auto g = w.root().group("keypoints");
    g.write("offsets", k.offsets);
    g.write("xyz", k.xyz, {k.index.size(), 3});
    g.write("index", k.index);
    g.write("response", k.response);
    w.commit();
  }
  try {
    readKeypoints(d / "bad.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("offsets"), std::string::npos) << e.what();
  }
}

TEST(H5Writer, NothingAppearsUntilCommitAndAbandonedWritesLeaveNoFile) {
  TempDir d("schema");
  {
    H5Writer w(d / "x.h5");
    w.root().attr("a", std::int64_t{1});
    EXPECT_FALSE(semloc::test::fs::exists(d / "x.h5"));
  }  // destroyed without commit
  EXPECT_FALSE(semloc::test::fs::exists(d / "x.h5"));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : semloc::test::fs::directory_iterator(d.path())) ++files;
  EXPECT_EQ(files, 0u) << "temporary file left behind";
  {
    H5Writer w(d / "x.h5");
    w.root().attr("a", std::int64_t{1});
    w.commit();
  }
  EXPECT_TRUE(semloc::test::fs::exists(d / "x.h5"));
}

// Streaming storage: chunked, compressed, checksummed datasets whose bytes do
// not depend on how the rows were batched, and damaged bytes are an error.
namespace {

DescriptorSet manyDescriptors(std::size_t frames, std::size_t per, std::uint32_t dim) {
  DescriptorSet d;
  d.sequence = "s";
  d.classes.code = {"A"};
  d.classes.name = {"A"};
  d.detector = "us";
  d.feature = "toy";
  d.dim = dim;
  d.offsets = {0};
  for (std::size_t f = 0; f < frames; ++f) {
    d.frames.id.push_back("f" + std::to_string(f));
    d.frames.cloud.push_back("c" + std::to_string(f));
    d.frames.label.push_back(0);
    const std::size_t n = per + (f * 7919) % per;  // ragged
    for (std::size_t j = 0; j < n; ++j) {
      for (std::uint32_t c = 0; c < dim; ++c) d.values.push_back(float((f * 31 + j * 7 + c) % 97) / 97.f);
      d.keypoint.push_back(static_cast<std::int64_t>(j));
    }
    d.offsets.push_back(d.keypoint.size());
    d.keypoints.push_back(n + 1);
    d.dropped.push_back(1);
  }
  return d;
}

}  // namespace

TEST(Storage, AppendBatchingDoesNotChangeTheBytes) {
  TempDir d("storage");
  const auto ds = manyDescriptors(40, 900, 33);  // several chunks of 3,971 rows
  writeDescriptors(d / "whole.h5", ds);          // frame by frame
  {
    // the same frames, appended through the writer as the stages do
    DescriptorWriter w(d / "stream.h5", ds);
    for (std::size_t i = 0; i < ds.frames.size(); ++i) {
      const auto a = ds.offsets[i], b = ds.offsets[i + 1];
      w.append(std::vector<float>(ds.values.begin() + a * 33, ds.values.begin() + b * 33),
               std::vector<std::int64_t>(ds.keypoint.begin() + a, ds.keypoint.begin() + b), ds.keypoints[i],
               ds.dropped[i]);
    }
    w.commit();
  }
  EXPECT_EQ(semloc::test::readText(d / "whole.h5"), semloc::test::readText(d / "stream.h5"));
  // a row writer fed in odd batch sizes writes the same bytes as one fed whole
  auto rows = [&](const std::string& name, std::size_t batch) {
    H5Writer w(d / name);
    std::vector<float> v(10000 * 5);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = float(i % 1013);
    H5RowWriter r(w.root(), "x", H5Elem::F32, {5});
    for (std::size_t a = 0; a < 10000; a += batch) r.append(v.data() + a * 5, std::min<std::size_t>(batch, 10000 - a));
    r.finish();
    w.commit();
  };
  rows("b1.h5", 1);
  rows("b7.h5", 7);
  rows("b10000.h5", 10000);
  EXPECT_EQ(semloc::test::readText(d / "b1.h5"), semloc::test::readText(d / "b7.h5"));
  EXPECT_EQ(semloc::test::readText(d / "b1.h5"), semloc::test::readText(d / "b10000.h5"));
  // and reads back frame range by frame range
  DescriptorReader rd(d / "stream.h5");
  std::vector<float> part;
  std::vector<std::int64_t> kp;
  rd.read(10, 13, part, &kp);
  EXPECT_EQ(part, std::vector<float>(ds.values.begin() + ds.offsets[10] * 33, ds.values.begin() + ds.offsets[13] * 33));
  EXPECT_EQ(kp.size(), ds.offsets[13] - ds.offsets[10]);
}

TEST(Storage, DatasetsAreChunkedCompressedAndChecksummed) {
  TempDir d("storage");
  const auto ds = manyDescriptors(20, 500, 33);
  writeDescriptors(d / "x.h5", ds);
  H5::H5File f(d / "x.h5", H5F_ACC_RDONLY);
  H5::DataSet v = f.openDataSet("/descriptors/values");
  H5::DSetCreatPropList p = v.getCreatePlist();
  EXPECT_EQ(p.getLayout(), H5D_CHUNKED);
  hsize_t chunk[2];
  p.getChunk(2, chunk);
  EXPECT_EQ(chunk[1], 33u);
  EXPECT_EQ(chunk[0], chunkRows(33 * 4));
  std::vector<H5Z_filter_t> filters;
  for (int i = 0; i < p.getNfilters(); ++i) {
    unsigned flags = 0;
    size_t nelem = 0;
    unsigned cd[8];
    char name[64];
    unsigned config = 0;
    filters.push_back(p.getFilter(i, flags, nelem, cd, sizeof name, name, config));
  }
  EXPECT_EQ(filters, (std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE, H5Z_FILTER_FLETCHER32}));
  // compressed: smaller than the raw floats
  EXPECT_LT(v.getStorageSize(), ds.values.size() * sizeof(float));
}

TEST(Storage, ADamagedByteInsideTheDescriptorsIsAnErrorNamingFileAndDataset) {
  TempDir d("storage");
  const auto ds = manyDescriptors(20, 500, 33);
  writeDescriptors(d / "x.h5", ds);
  haddr_t offset = 0;
  {
    H5::H5File f(d / "x.h5", H5F_ACC_RDONLY);
    H5::DataSet v = f.openDataSet("/descriptors/values");
    hsize_t origin[2] = {0, 0};
    haddr_t addr = 0;
    hsize_t size = 0;
    ASSERT_GE(H5Dget_chunk_info_by_coord(v.getId(), origin, nullptr, &addr, &size), 0);
    offset = addr + size / 2;
  }
  std::string bytes = semloc::test::readText(d / "x.h5");
  bytes[offset] = static_cast<char>(bytes[offset] ^ 0x5a);
  semloc::test::writeText(d / "x.h5", bytes);
  try {
    readDescriptors(d / "x.h5");
    FAIL() << "damaged data read without error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(d / "x.h5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("descriptors/values"), std::string::npos) << msg;
    EXPECT_NE(msg.find("damaged"), std::string::npos) << msg;
  }
}

TEST(Provenance, OneJsonFormRoundTripsAndIsCheckedOnRead) {
  Provenance p;
  p.stage = "describe";
  p.params = {{"feature", "fpfh"}, {"k", 8}, {"seed", std::uint64_t{18446744073709551615u}}};
  p.inputs = Json::array({{{"path", "a.h5"}, {"xxh3_64", "0123456789abcdef"}}});
  p.version = "1.2.3";
  const Json j = p.toJson();
  EXPECT_EQ(j.dump(), R"({"inputs":[{"path":"a.h5","xxh3_64":"0123456789abcdef"}],"params":{"feature":"fpfh","k":8,)"
                      R"("seed":18446744073709551615},"stage":"describe","version":"1.2.3"})");
  const Provenance q = Provenance::fromJson(j);
  EXPECT_EQ(q.toJson(), j);
  EXPECT_TRUE(q.params.at("seed").is_number_unsigned());

  auto broken = [&](const char* key, const Json& v) {
    Json b = j;
    b[key] = v;
    return semloc::test::errorOf([&] { Provenance::fromJson(b); });
  };
  Json no_stage = j;
  no_stage.erase("stage");
  EXPECT_NE(semloc::test::errorOf([&] { Provenance::fromJson(no_stage); }).find("no stage"), std::string::npos);
  EXPECT_NE(broken("stage", 3).find("stage"), std::string::npos);
  EXPECT_NE(broken("version", nullptr).find("version"), std::string::npos);
  EXPECT_NE(broken("params", Json::array()).find("params is not a JSON object"), std::string::npos);
  EXPECT_NE(broken("params", nullptr).find("params"), std::string::npos);
  EXPECT_NE(broken("inputs", Json::object()).find("inputs is not a JSON array"), std::string::npos);
  EXPECT_NE(broken("inputs", Json::array({{{"path", "a.h5"}}})).find("an input is not"), std::string::npos);
  EXPECT_NE(broken("inputs", Json::array({"a.h5"})).find("an input is not"), std::string::npos);
  EXPECT_NE(semloc::test::errorOf([] { Provenance::fromJson(Json::array()); }).find("not a JSON object"),
            std::string::npos);
}

TEST(Provenance, AnArtifactWhoseProvenanceIsNotAProvenanceIsRefusedNamingTheFile) {
  TempDir d("schema");
  auto k = sampleKeypoints();
  k.prov.params = Json::array({1, 2});  // the writer writes what it is given; the reader checks
  writeKeypoints(d / "kp.h5", k);
  const std::string e = semloc::test::errorOf([&] { readKeypoints(d / "kp.h5"); });
  EXPECT_NE(e.find(d / "kp.h5"), std::string::npos) << e;
  EXPECT_NE(e.find("provenance: params is not a JSON object"), std::string::npos) << e;

  k = sampleKeypoints();
  writeKeypoints(d / "ok.h5", k);
  const KeypointSet back = readKeypoints(d / "ok.h5");
  EXPECT_EQ(back.prov.params, k.prov.params);
  EXPECT_EQ(back.prov.inputs, k.prov.inputs);
  EXPECT_EQ(back.prov.version, SEMLOC_VERSION) << "filled on write";
}
