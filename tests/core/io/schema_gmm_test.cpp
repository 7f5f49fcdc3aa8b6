// The dictionary's optional /gmm group (cluster --gmm): round trip, absence
// when there is none, the codebook covering it, and every refusal of the
// reader naming the file.
#include <gtest/gtest.h>

#include <cmath>

#include "semloc/error.hpp"
#include "semloc/schema.hpp"
#include "test_support.hpp"

using namespace semloc;
using namespace semloc::test;

namespace {

Dictionary smallDictionary(bool with_gmm) {
  Dictionary d;
  d.prov.stage = "cluster";
  d.detector = "us";
  d.feature = "fpfh";
  d.dim = 2;
  d.k = 3;
  d.centroids = {1, 2, 3, 4, 5, 6};
  d.cluster_size = {4, 5, 6};
  d.seed = 9;
  d.iterations = 12;
  d.samples = 15;
  d.inertia = 1.25;
  if (with_gmm) d.gmm = DictionaryGmm{{0.25f, 0.25f, 0.5f}, {1, 2, 3, 4, 5, 6.5f}, {1, 0.5f, 2, 2, 3, 0.125f}, 7, -3.5,
                                      0.01, true};
  return d;
}

}  // namespace

TEST(SchemaGmm, RoundTripAndAbsentWithoutOne) {
  TempDir d("gmm");
  const Dictionary with = smallDictionary(true);
  writeDictionary(d / "g.h5", with);
  const Dictionary r = readDictionary(d / "g.h5");
  ASSERT_TRUE(r.gmm.has_value());
  EXPECT_EQ(r.gmm->weights, with.gmm->weights);
  EXPECT_EQ(r.gmm->means, with.gmm->means);
  EXPECT_EQ(r.gmm->variances, with.gmm->variances);
  EXPECT_EQ(r.gmm->iterations, 7u);
  EXPECT_DOUBLE_EQ(r.gmm->log_likelihood, -3.5);
  EXPECT_DOUBLE_EQ(r.gmm->variance_floor, 0.01);
  EXPECT_TRUE(r.gmm->converged);
  EXPECT_EQ(r.codebook(), with.codebook());
  const Dictionary plain = smallDictionary(false);
  writeDictionary(d / "p.h5", plain);
  EXPECT_FALSE(readDictionary(d / "p.h5").gmm.has_value());
  EXPECT_EQ(run("h5ls " + (d / "p.h5")).output.find("gmm"), std::string::npos) << "no /gmm group without a GMM";
  // the codebook: the centroids alone without a GMM (as before), the GMM too with one
  EXPECT_NE(plain.codebook(), with.codebook());
  Dictionary other = with;
  other.gmm->variances[0] = 1.5f;
  EXPECT_NE(other.codebook(), with.codebook()) << "another GMM over the same centroids is another dictionary";
}

TEST(SchemaGmm, ReaderRefusesABadGmmNamingTheFile) {
  TempDir d("gmm");
  auto refused = [&](const std::string& name, Dictionary dict, const std::string& what) {
    writeDictionary(d / name, dict);
    const std::string msg = errorOf([&] { readDictionary(d / name); });
    EXPECT_NE(msg.find(d / name), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  };
  Dictionary dict = smallDictionary(true);
  dict.gmm->weights = {0.5f, 0.5f, 0.5f};
  refused("sum.h5", dict, "gmm/weights: sum to 1.5");
  dict = smallDictionary(true);
  dict.gmm->weights = {-0.25f, 0.75f, 0.5f};
  refused("neg.h5", dict, "gmm/weights: has a weight that is negative");
  dict = smallDictionary(true);
  dict.gmm->variances[3] = 0.f;
  refused("var0.h5", dict, "gmm/variances: has a variance that is not > 0");
  dict = smallDictionary(true);
  dict.gmm->means[1] = std::nanf("");
  refused("nan.h5", dict, "gmm/means: has a value that is not finite");
  // a shape that is not k x dim, or a dataset missing (edited with h5py)
  dict = smallDictionary(true);
  writeDictionary(d / "shape.h5", dict);
  writeText(d / "edit.py", "import shutil, sys, h5py, numpy\n"
                          "shutil.copy(sys.argv[1], sys.argv[2])\n"
                          "with h5py.File(sys.argv[1], 'r+') as f:\n"
                          "    del f['gmm/means']\n"
                          "    f['gmm/means'] = numpy.zeros((2, 2), 'f4')\n"
                          "with h5py.File(sys.argv[2], 'r+') as f:\n"
                          "    del f['gmm/variances']\n");
  auto r = run("/usr/bin/python3 " + (d / "edit.py") + " " + (d / "shape.h5") + " " + (d / "missing.h5") + " 2>&1");
  if (r.exit_code != 0 && r.output.find("No module named") != std::string::npos) GTEST_SKIP() << "no h5py";
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string msg = errorOf([&] { readDictionary(d / "shape.h5"); });
  EXPECT_NE(msg.find(d / "shape.h5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("gmm/means: shape does not match k x dim"), std::string::npos) << msg;
  msg = errorOf([&] { readDictionary(d / "missing.h5"); });
  EXPECT_NE(msg.find(d / "missing.h5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("variances"), std::string::npos) << msg;
}
