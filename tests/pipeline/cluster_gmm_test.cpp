// cluster --gmm, the executable: the dictionary gains /gmm and its provenance
// the EM options, byte for byte the same whatever --threads; without --gmm
// nothing changes; its usage errors; a dictionary whose GMM is bad is refused
// by the stage that reads it, naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "semloc/schema.hpp"
#include "test_support.hpp"

using namespace semloc;
using namespace semloc::test;

namespace {

// 30 frames x 60 descriptors of dim 8 around 5 centres
void writeDescriptors(const TempDir& d) {
  DescriptorSet ds;
  ds.sequence = "s";
  ds.classes.code = {"CR", "HA"};
  ds.classes.name = {"Corridor", "Hall"};
  ds.detector = "us";
  ds.feature = "fpfh";
  ds.dim = 8;
  ds.offsets = {0};
  std::mt19937 rng(5);
  std::normal_distribution<float> nd(0.f, 1.f);
  for (int f = 0; f < 30; ++f) {
    ds.frames.id.push_back("f" + std::to_string(f));
    ds.frames.cloud.push_back(d / ("f" + std::to_string(f) + ".pcd"));
    ds.frames.label.push_back(f % 2);
    for (int i = 0; i < 60; ++i) {
      for (int j = 0; j < 8; ++j) ds.values.push_back(float((i % 5) * (j % 3)) + 0.5f * nd(rng));
      ds.keypoint.push_back(i);
    }
    ds.offsets.push_back(ds.keypoint.size());
    ds.keypoints.push_back(60);
    ds.dropped.push_back(0);
  }
  semloc::writeDescriptors(d / "d.h5", ds);
}

}  // namespace

TEST(ClusterGmm, WritesTheGmmTheSameWhateverTheThreads) {
  TempDir d("cgmm");
  writeDescriptors(d);
  const std::string base = bin("cluster") + " --descriptors " + (d / "d.h5") + " -k 6 --quiet";
  for (const char* t : {"1", "2"}) {
    auto r = run(base + " --gmm --gmm-iterations 12 --threads " + t + " --out " + (d / ("g" + std::string(t) + ".h5")));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  EXPECT_TRUE(sameBytes(d / "g1.h5", d / "g2.h5")) << "--threads 1 and 2 must write the same bytes";
  auto r = run(base + " --out " + (d / "plain.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Dictionary g = readDictionary(d / "g1.h5"), plain = readDictionary(d / "plain.h5");
  ASSERT_TRUE(g.gmm.has_value());
  EXPECT_FALSE(plain.gmm.has_value());
  EXPECT_EQ(g.centroids, plain.centroids) << "the k-means words are the same with or without --gmm";
  EXPECT_GE(g.gmm->iterations, 1u);
  EXPECT_LE(g.gmm->iterations, 12u);
  EXPECT_TRUE(std::isfinite(g.gmm->log_likelihood));
  EXPECT_EQ(g.gmm->weights.size(), 6u);
  EXPECT_EQ(g.gmm->means.size(), 48u);
  EXPECT_EQ(g.prov.params.at("gmm").dump(), R"({"iterations":12,"tolerance":0.001,"variance_floor":0.001})");
  EXPECT_FALSE(plain.prov.params.contains("gmm")) << "the default dictionary's provenance is unchanged";
  EXPECT_EQ(plain.prov.params.dump(), R"({"max_iterations":100,"max_samples":100000,"seed":1,"tolerance":0.0001})");
  // the report says what EM did
  r = run(base + " --gmm --out " + (d / "g3.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("EM iterations"), std::string::npos) << r.output;
}

TEST(ClusterGmm, UsageErrors) {
  TempDir d("cgmm");
  writeDescriptors(d);
  const std::string base = bin("cluster") + " --descriptors " + (d / "d.h5") + " -k 6 --out " + (d / "x.h5");
  for (const auto& [opts, what] : {std::pair{"--gmm-iterations 5", "--gmm-iterations needs --gmm"},
                                   std::pair{"--gmm-variance-floor 0.1", "--gmm-variance-floor needs --gmm"},
                                   std::pair{"--gmm --gmm-variance-floor 0", "--gmm-variance-floor must be > 0"},
                                   std::pair{"--gmm --gmm-tolerance -1", "--gmm-tolerance must be >= 0"}}) {
    auto r = run(base + " " + opts + " 2>&1");
    EXPECT_EQ(r.exit_code, 2) << opts << "\n" << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d / "x.h5"));
  }
}

// encode reads the dictionary (readDictionary): a GMM whose weights do not
// sum to 1 is refused there, naming the file; nothing is written.
TEST(ClusterGmm, ABadGmmIsRefusedNamingTheDictionary) {
  TempDir d("cgmm");
  writeDescriptors(d);
  auto r = run(bin("cluster") + " --descriptors " + (d / "d.h5") + " -k 6 --gmm --quiet --out " + (d / "g.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Dictionary g = readDictionary(d / "g.h5");
  g.gmm->weights[0] += 0.5f;
  writeDictionary(d / "bad.h5", g);
  r = run(bin("encode") + " --descriptors " + (d / "d.h5") + " --dictionary " + (d / "bad.h5") + " --out " +
          (d / "h.h5") + " 2>&1");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(d / "bad.h5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("gmm/weights"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "h.h5"));
}
