// semloc's own FPFH / PFH / PFHRGB (semloc/pair_features.hpp) against PCL,
// step by step (replayed sums, radius search, pair bins) and as whole
// descriptors on a real Kinect frame, in PCL-exact and bounded mode.
#include <gtest/gtest.h>
#include <pcl/features/fpfh.h>
#include <pcl/features/pfh.h>
#include <pcl/features/pfh_tools.h>
#include <pcl/features/pfhrgb.h>
#include <pcl/search/kdtree.h>
#include <tbb/global_control.h>

#include <cmath>
#include <array>
#include <cstring>
#include <map>
#include <numeric>
#include <random>

#include "semloc/cloud.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/normals.hpp"
#include "semloc/pair_features.hpp"
#include "semloc/parallel.hpp"
#include "semloc/plugins.hpp"
#include "test_support.hpp"

namespace {

using namespace semloc;
using semloc::test::kinectDir;

const std::string kFrame = "office1.pcd";  // 640x480, 254k valid points, 37k us keypoints

struct Data {
  FrameCloud frame;
  std::shared_ptr<const Normals> normals;
  KeypointList us;  // us keypoints (radius 0.03)
};

const Data& data() {
  static const Data d = [] {
    Data x;
    x.frame = loadFrame(kinectDir() + "/" + kFrame);
    x.normals = computeNormals(x.frame, resolveParams(normalParamSpecs(), {}, "normals"));
    const auto& info = DetectorRegistry::instance().get("us");
    x.us = info.make(resolveParams(info.params, {}, "us"))->detect(x.frame);
    return x;
  }();
  return d;
}

KeypointList everyNth(const KeypointList& k, std::size_t step) {
  KeypointList o;
  for (std::size_t i = 0; i < k.size(); i += step) {
    o.xyz.insert(o.xyz.end(), {k.xyz[3 * i], k.xyz[3 * i + 1], k.xyz[3 * i + 2]});
    o.index.push_back(k.index[i]);
    o.response.push_back(k.response[i]);
  }
  return o;
}

// ---------------------------------------------------------------- replaySum

float naiveSum(float c, std::uint64_t k) {
  float s = 0.f;
  for (std::uint64_t i = 0; i < k; ++i) s += c;
  return s;
}

TEST(PairFeatures, ReplaySumEqualsTheLoopBitForBit) {
  std::mt19937 rng(7);
  std::vector<float> incs;
  // the increments PCL uses: 100 / (n - 1) (FPFH), 100 / (n (n - 1) / 2) (PFH, PFHRGB)
  for (std::uint64_t n = 2; n < 1200; n += 7) {
    incs.push_back(100.0f / static_cast<float>(n - 1));
    incs.push_back(100.0f / static_cast<float>(n * (n - 1) / 2));
  }
  std::uniform_real_distribution<float> u(-20.f, 8.f);
  for (int i = 0; i < 200; ++i) incs.push_back(std::exp2(u(rng)));
  // exact halves of an ulp somewhere (ties to even on the way)
  for (int e = -10; e < 10; ++e) incs.push_back(std::ldexp(3.0f, e - 24) + std::ldexp(1.0f, e));
  std::uniform_int_distribution<std::uint64_t> kk(0, 60000);
  for (float c : incs)
    for (std::uint64_t k : {std::uint64_t(0), std::uint64_t(1), std::uint64_t(2), std::uint64_t(3), kk(rng), kk(rng)}) {
      const float a = replaySum(c, k), b = naiveSum(c, k);
      ASSERT_EQ(std::memcmp(&a, &b, 4), 0) << "incr " << c << " count " << k << ": " << a << " vs " << b;
    }
  // one table, every count on the way
  for (float c : {100.0f / 639.0f, 100.0f / 204480.0f, 0.37f, 3.0f}) {
    ReplayTable t;
    t.build(c, 100000);
    float s = 0.f;
    for (std::uint64_t k = 0; k <= 100000; ++k) {
      const float a = t.at(k);
      ASSERT_EQ(std::memcmp(&a, &s, 4), 0) << "incr " << c << " count " << k;
      s += c;
    }
  }
  // long runs that cross many binades and stall
  for (float c : {1e-3f, 0.0123f, 100.0f / 204480.0f, 3.0f})
    for (std::uint64_t k : {std::uint64_t(409000), std::uint64_t(3000000)}) {
      const float a = replaySum(c, k), b = naiveSum(c, k);
      ASSERT_EQ(std::memcmp(&a, &b, 4), 0) << "incr " << c << " count " << k;
    }
}

// ---------------------------------------------------------------- radius search

TEST(PairFeatures, GridSearchEqualsFlannSortedSearch) {
  const auto& d = data();
  const Surface s = makeSurface(d.frame, *d.normals, 0.0);
  const PointSoA soa = surfaceSoA(d.frame, *d.normals, 0.0);
  ASSERT_EQ(soa.size(), s.cloud->size());
  for (double radius : {0.05, 0.013}) {
    RadiusGrid grid(soa.x.data(), soa.y.data(), soa.z.data(), soa.size(), radius);
    pcl::Indices nn;
    std::vector<float> d2;
    std::vector<std::int32_t> gi;
    std::vector<float> gd;
    std::size_t queries = 0;
    auto check = [&](const PointT& q) {
      s.tree->radiusSearch(q, radius, nn, d2);
      gi.clear();
      gd.clear();
      grid.search(q.x, q.y, q.z, gi, gd);
      RadiusGrid::sortFlann(gi, gd);
      ASSERT_EQ(gi.size(), nn.size()) << "query " << q;
      for (std::size_t i = 0; i < nn.size(); ++i) {
        ASSERT_EQ(gi[i], nn[i]) << "query " << q << " rank " << i;
        ASSERT_EQ(std::memcmp(&gd[i], &d2[i], 4), 0) << "query " << q << " rank " << i;
      }
      ++queries;
    };
    for (std::size_t i = 0; i < s.cloud->size(); i += 101) check((*s.cloud)[i]);
    // queries that are not surface points, some outside the cloud
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.3f, 0.3f);
    for (std::size_t i = 0; i < s.cloud->size(); i += 997) {
      PointT q = (*s.cloud)[i];
      q.x += u(rng), q.y += u(rng), q.z += u(rng);
      check(q);
    }
    EXPECT_GT(queries, 2000u);
  }
}

// ---------------------------------------------------------------- pair bins

constexpr float kDPi = 1.0f / (2.0f * static_cast<float>(M_PI));
int clampBin(int h, int nr) { return std::min(nr - 1, std::max(0, h)); }
// PCL 1.13's binning (pfh.hpp, fpfh.hpp, pfhrgb.hpp), copied
int pclAngle(float f, int nr) { return clampBin(static_cast<int>(std::floor(nr * ((f + M_PI) * kDPi))), nr); }
int pclUnit(float f, int nr) { return clampBin(static_cast<int>(std::floor(nr * ((f + 1.0) * 0.5))), nr); }
int pclUnitF(float f, int nr) {
  const float v = nr * ((f + 1.0) * 0.5);
  return clampBin(static_cast<int>(std::floor(v)), nr);
}

struct Mismatch {
  std::size_t pairs = 0, bad = 0;
};

// Every pair (source, neighbour) of the sources, ours against PCL's function.
Mismatch comparePairs(const PointSoA& soa, const std::vector<std::int32_t>& sources,
                      const std::vector<std::vector<std::int32_t>>& targets, int nr, bool rgb) {
  Mismatch m;
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const auto si = sources[s];
    const auto& t = targets[s];
    std::vector<std::uint8_t> b1(t.size()), b2(t.size()), b3(t.size()), st(t.size());
    if (rgb)
      pairBinsRgb(soa, si, t.data(), t.size(), nr, b1.data(), b2.data(), b3.data(), st.data());
    else
      pairBinsPfh(soa, si, t.data(), t.size(), nr, b1.data(), b2.data(), b3.data(), st.data());
    const Eigen::Vector4f p1(soa.x[si], soa.y[si], soa.z[si], 1.f), n1(soa.nx[si], soa.ny[si], soa.nz[si], 0.f);
    const Eigen::Vector4i c1(soa.r[si], soa.g[si], soa.b[si], 0);
    for (std::size_t k = 0; k < t.size(); ++k) {
      const auto j = t[k];
      const Eigen::Vector4f p2(soa.x[j], soa.y[j], soa.z[j], 1.f), n2(soa.nx[j], soa.ny[j], soa.nz[j], 0.f);
      const Eigen::Vector4i c2(soa.r[j], soa.g[j], soa.b[j], 0);
      float f[7];
      const bool ok = rgb ? pcl::computeRGBPairFeatures(p1, n1, c1, p2, n2, c2, f[0], f[1], f[2], f[3], f[4], f[5], f[6])
                          : pcl::computePairFeatures(p1, n1, p2, n2, f[0], f[1], f[2], f[3]);
      ++m.pairs;
      bool same = (st[k] == 0) == ok;
      if (same && ok) {
        same = b1[k] == pclAngle(f[0], nr) && b2[k] == (rgb ? pclUnitF(f[1], nr) : pclUnit(f[1], nr)) &&
               b3[k] == (rgb ? pclUnitF(f[2], nr) : pclUnit(f[2], nr));
      }
      if (!same) ++m.bad;
    }
  }
  return m;
}

TEST(PairFeatures, PairBinsEqualPclOnRealNeighbourhoods) {
  const auto& d = data();
  const Surface s = makeSurface(d.frame, *d.normals, 0.0);
  const PointSoA soa = surfaceSoA(d.frame, *d.normals, 0.0);
  ASSERT_EQ(soa.size(), s.cloud->size());
  RadiusGrid grid(soa.x.data(), soa.y.data(), soa.z.data(), soa.size(), 0.05);
  std::vector<std::int32_t> sources;
  std::vector<std::vector<std::int32_t>> targets;
  for (std::size_t i = 0; i < soa.size(); i += 151) {
    std::vector<std::int32_t> idx;
    std::vector<float> d2;
    grid.search(soa.x[i], soa.y[i], soa.z[i], idx, d2);
    sources.push_back(static_cast<std::int32_t>(i));
    targets.push_back(idx);
  }
  const auto before = exactPairCount();
  for (int nr : {11, 5}) {
    const auto a = comparePairs(soa, sources, targets, nr, false);
    EXPECT_GT(a.pairs, 50000u);
    EXPECT_EQ(a.bad, 0u) << "pfh-style pairs differing from PCL, nr " << nr << ", of " << a.pairs;
  }
  const auto c = comparePairs(soa, sources, targets, 5, true);
  EXPECT_EQ(c.bad, 0u) << "rgb pairs differing from PCL, of " << c.pairs;
  std::cout << "[ pairs    ] " << c.pairs << " per kind; exact-path pairs " << exactPairCount() - before << "\n";
}

TEST(PairFeatures, PairBinsEqualPclOnDegenerateAndEdgePairs) {
  // coincident points, normals parallel to the offset, mirrored normals (ties
  // of PCL's acos test), grid points on a plane (values on bin edges)
  PointSoA soa;
  std::vector<std::array<float, 6>> pts;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) pts.push_back({0.01f * i, 0.01f * j, 1.f, 0.f, 0.f, -1.f});
  pts.push_back({0.f, 0.f, 1.f, 0.f, 0.f, -1.f});      // coincident with the first
  pts.push_back({0.f, 0.f, 1.02f, 0.f, 0.f, -1.f});    // along the normal
  pts.push_back({0.02f, 0.f, 1.f, 0.6f, 0.f, -0.8f});  // mirrored tilts
  pts.push_back({0.04f, 0.f, 1.f, -0.6f, 0.f, -0.8f});
  // neighbours along a (float-normalized, so not exactly unit) normal: |n.d| / |d| can exceed 1
  for (int i = 0; i < 60; ++i) {
    float n[3] = {u(rng), u(rng), u(rng)};
    const float l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (auto& c : n) c /= l;
    const float t = 0.001f + 0.02f * std::fabs(u(rng));
    pts.push_back({0.f, 0.f, 1.f, n[0], n[1], n[2]});
    pts.push_back({t * n[0], t * n[1], 1.f + t * n[2], n[0], n[1], n[2]});
  }
  for (int i = 0; i < 200; ++i) {
    float n[3] = {u(rng), u(rng), u(rng)};
    const float l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    pts.push_back({0.05f * u(rng), 0.05f * u(rng), 1.f + 0.05f * u(rng), n[0] / l, n[1] / l, n[2] / l});
  }
  soa.resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    soa.x[i] = pts[i][0], soa.y[i] = pts[i][1], soa.z[i] = pts[i][2];
    soa.nx[i] = pts[i][3], soa.ny[i] = pts[i][4], soa.nz[i] = pts[i][5];
    soa.r[i] = static_cast<std::uint8_t>(i * 37), soa.g[i] = static_cast<std::uint8_t>(255 - i),
    soa.b[i] = static_cast<std::uint8_t>(i % 3 ? 0 : 128);
  }
  std::vector<std::int32_t> sources, all(pts.size());
  std::iota(all.begin(), all.end(), 0);
  std::vector<std::vector<std::int32_t>> targets;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    sources.push_back(static_cast<std::int32_t>(i));
    targets.push_back(all);
  }
  for (int nr : {11, 5}) EXPECT_EQ(comparePairs(soa, sources, targets, nr, false).bad, 0u) << nr;
  EXPECT_EQ(comparePairs(soa, sources, targets, 5, true).bad, 0u);
}

// ---------------------------------------------------------------- descriptors

FeatureOutput run(const std::string& feature, const std::string& backend, const KeypointList& kps,
                  const std::string& voxel) {
  const auto& d = data();
  const auto& info = FeatureRegistry::instance().get(feature);
  auto f = info.make(resolveParams(info.params, {"backend=" + backend, "surface_voxel=" + voxel}, feature));
  return f->compute(FeatureInput{d.frame, *d.normals, kps});
}

void expectSameDescriptors(const std::string& feature, const KeypointList& kps, const std::string& voxel) {
  const auto ours = run(feature, "native", kps, voxel);
  const auto pcl = run(feature, "pcl", kps, voxel);
  ASSERT_EQ(ours.keypoint, pcl.keypoint) << feature << ": the same keypoints are described";
  ASSERT_EQ(ours.dropped, pcl.dropped);
  ASSERT_EQ(ours.values.size(), pcl.values.size());
  ASSERT_GT(ours.keypoint.size(), kps.size() / 2);
  double worst = 0;
  std::size_t differing = 0;
  for (std::size_t i = 0; i < ours.values.size(); ++i) {
    const double e = std::fabs(double(ours.values[i]) - double(pcl.values[i]));
    worst = std::max(worst, e);
    differing += ours.values[i] != pcl.values[i];
  }
  EXPECT_LE(worst, 1e-5) << feature << " surface_voxel=" << voxel;
  std::cout << "[ " << feature << " ] voxel " << voxel << ": " << ours.keypoint.size() << " descriptors, max |diff| "
            << worst << ", values not bit-identical " << differing << " of " << ours.values.size() << "\n";
}

TEST(PairFeatures, FpfhEqualsPcl) {
  // subsets: the PCL side is what takes the time
  expectSameDescriptors("fpfh", everyNth(data().us, 151), "0");
  expectSameDescriptors("fpfh", everyNth(data().us, 3), "0.01");
}

TEST(PairFeatures, PfhEqualsPcl) {
  expectSameDescriptors("pfh", everyNth(data().us, 499), "0");
  expectSameDescriptors("pfh", everyNth(data().us, 29), "0.01");
}

TEST(PairFeatures, PfhrgbEqualsPcl) {
  expectSameDescriptors("pfhrgb", everyNth(data().us, 499), "0");
  expectSameDescriptors("pfhrgb", everyNth(data().us, 37), "0.01");
}

TEST(PairFeatures, SameOutputWhateverTheThreadCount) {
  const auto kps = everyNth(data().us, 17);
  for (const char* f : {"fpfh", "pfh", "pfhrgb"}) {
    const auto two = run(f, "native", kps, "0.01");
    FeatureOutput one;
    {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
      one = run(f, "native", kps, "0.01");
    }
    EXPECT_EQ(one.keypoint, two.keypoint) << f;
    EXPECT_EQ(one.values, two.values) << f;
  }
}

TEST(PairFeatures, UnknownBackendIsRefused) {
  const auto& info = FeatureRegistry::instance().get("fpfh");
  EXPECT_THROW(info.make(resolveParams(info.params, {"backend=gpu"}, "fpfh")), Error);
}

}  // namespace

namespace {

// A frame with duplicated points (pairs PCL cannot compute: PFH and FPFH
// count them with f = 0, PFHRGB with the colour of the last pair that
// worked), against one plain PCL estimator over every keypoint in order, as
// a user's program would run it.
template <class Estimator, class Signature>
void expectPlainPcl(const std::string& feature, const FrameCloud& frame, const Normals& normals,
                    const KeypointList& kps) {
  const auto& info = FeatureRegistry::instance().get(feature);
  const auto ours =
      info.make(resolveParams(info.params, {"surface_voxel=0"}, feature))->compute(FeatureInput{frame, normals, kps});
  const Surface s = makeSurface(frame, normals, 0.0);
  auto kp = std::make_shared<Cloud>();
  for (std::size_t i = 0; i < kps.size(); ++i) kp->push_back((*frame.cloud)[static_cast<std::size_t>(kps.index[i])]);
  Estimator est;
  est.setInputCloud(kp);
  est.setSearchSurface(s.cloud);
  est.setInputNormals(s.normals);
  est.setSearchMethod(s.tree);
  est.setRadiusSearch(0.05);
  pcl::PointCloud<Signature> ref;
  est.compute(ref);
  ASSERT_GT(ours.keypoint.size(), 10u);
  const int dim = Signature::descriptorSize();
  for (std::size_t r = 0; r < ours.keypoint.size(); ++r)
    for (int d = 0; d < dim; ++d)
      ASSERT_EQ(ours.values[r * dim + d], ref[static_cast<std::size_t>(ours.keypoint[r])].histogram[d])
          << feature << " keypoint " << ours.keypoint[r] << " bin " << d;
}

TEST(PairFeatures, PairsPclCannotComputeCountAsPclCountsThem) {
  auto cloud = std::make_shared<Cloud>(48, 36);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> col(0, 255);
  for (int v = 0; v < 36; ++v)
    for (int u = 0; u < 48; ++u) {
      auto& p = (*cloud)(u, v);
      const float x = 0.006f * (u - 24), y = 0.006f * (v - 18);
      p.x = x, p.y = y, p.z = 1.0f + 0.3f * x + 0.02f * std::sin(40.f * x) * std::cos(30.f * y);
      p.r = static_cast<std::uint8_t>(col(rng)), p.g = static_cast<std::uint8_t>(col(rng)),
      p.b = static_cast<std::uint8_t>(col(rng)), p.a = 255;
      if (u % 5 == 1) p = (*cloud)(u - 1, v);  // a duplicate of its left neighbour
    }
  FrameCloud frame;
  frame.path = "synthetic";
  frame.cloud = cloud;
  frame.has_color = true;
  const auto normals = computeNormals(frame, resolveParams(normalParamSpecs(), {"normal_smoothing=4"}, "normals"));
  KeypointList kps;
  for (std::size_t i = 0; i < cloud->size(); i += 13)
    if (std::isfinite((*normals)[i].normal_x)) {
      const auto& p = (*cloud)[i];
      kps.xyz.insert(kps.xyz.end(), {p.x, p.y, p.z});
      kps.index.push_back(static_cast<std::int64_t>(i));
      kps.response.push_back(0.f);
    }
  expectPlainPcl<pcl::FPFHEstimation<PointT, pcl::Normal, pcl::FPFHSignature33>, pcl::FPFHSignature33>(
      "fpfh", frame, *normals, kps);
  expectPlainPcl<pcl::PFHEstimation<PointT, pcl::Normal, pcl::PFHSignature125>, pcl::PFHSignature125>(
      "pfh", frame, *normals, kps);
  expectPlainPcl<pcl::PFHRGBEstimation<PointT, pcl::Normal, pcl::PFHRGBSignature250>, pcl::PFHRGBSignature250>(
      "pfhrgb", frame, *normals, kps);
}

}  // namespace
