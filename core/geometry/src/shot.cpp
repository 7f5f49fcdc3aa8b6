// semloc's own SHOT and Color-SHOT (see semloc/shot.hpp): PCL 1.13's
// shot_lrf.hpp (getLocalRF) and shot.hpp (createBinDistanceShape,
// interpolateSingleChannel / interpolateDoubleChannel, normalizeHistogram,
// RGB2CIELAB) step by step, with the same Eigen types and expressions where a
// value decides a bin, over RadiusGrid's neighbourhoods.
//
// Compiled with -O3 -fno-math-errno -fno-trapping-math -ffp-contract=off
// (core/CMakeLists.txt), like the pair features: no multiply-add is fused.
#include "semloc/shot.hpp"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "semloc/error.hpp"
#include "semloc/feature_support.hpp"
#include "semloc/parallel.hpp"

namespace semloc {

namespace {

// PCL's constants (shot.hpp, shot.h).
constexpr double kRad45 = 0.78539816339744830961566084581988;
constexpr double kRad90 = 1.5707963267948966192313216916398;
constexpr double kRad135 = 2.3561944901923449288469825374596;
constexpr double kRadPi78 = 2.7488935718910690836548129603691;
constexpr int kShapeBins = 10, kColorBins = 30, kSectors = 32, kMaxAngular = 32;
constexpr int kShapeDim = kSectors * (kShapeBins + 1);  // 352
constexpr int kColorDim = kSectors * (kColorBins + 1);  // 992

inline bool zeroDistance(double d) { return std::abs(d - 0.0) < 1E-15; }  // areEquals(double, double)

// atan2 and acos within 1e-14 of libm's (tests/core/geometry/shot_test.cpp
// measures it), about three times cheaper. Their values only move a vote by
// as much (every comparison of an angle with a sector edge that PCL makes is
// continuous there, or equivalent to a sign test on the exact coordinates):
// the descriptors stay within 1e-5 of PCL's.
// atan(t) = t + t^3 P(t^2) on |t| <= tan(pi / 8), P a least-squares fit of
// degree 8 (max error 4e-15).
constexpr double kAtanP[9] = {-0.3333333333333368,  0.19999999997801224,  -0.14285713941054937,
                              0.11111090185578844,  -0.0909026894626307,  0.07681214678536451,
                              -0.06552125817762802, 0.051733817936933685, -0.027301642686058624};
constexpr double kTanPi8 = 0.41421356237309503;
constexpr double kPi = 3.1415926535897932384626433832795;

inline double atanReduced(double t) {  // 0 <= t <= 1
  double off = 0;
  if (t > kTanPi8) {
    t = (t - 1) / (t + 1);
    off = kRad45;
  }
  const double z = t * t;
  double p = kAtanP[8];
  for (int k = 7; k >= 0; --k) p = p * z + kAtanP[k];
  return off + (t + t * z * p);
}

/// atan2(y, x), (x, y) != (0, 0); y == +0 with x < 0 gives +pi as libm does.
inline double fastAtan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const bool swap = ay > ax;
  double r = atanReduced(swap ? ax / ay : ay / ax);
  if (swap) r = kRad90 - r;
  if (x < 0) r = kPi - r;
  return y < 0 ? -r : r;
}

/// acos(c), -1 <= c <= 1.
inline double fastAcos(double c) { return fastAtan2(std::sqrt((1 - c) * (1 + c)), c); }

using VijMatrix = Eigen::Matrix<double, Eigen::Dynamic, 4>;

/// getLocalRF over a sorted neighbourhood; vij is the caller's buffer.
// *fragile (when not null) is set when the result may depend on the order of
// idx: a sign vote was even (PCL then reads the neighbours around the
// median), or the rounding of the covariance's sums could change a vote (a
// neighbour within 1e-9 of an axis' plane, or two eigenvalues within 1e-9 of
// each other, relative).
bool referenceFrame(const PointSoA& s, const float c[3], const std::int32_t* idx, const float* d2, std::size_t n,
                    double radius, VijMatrix& vij, float out[9], bool* fragile = nullptr) {
  const Eigen::Vector4f central(c[0], c[1], c[2], 1.f);
  if (static_cast<std::size_t>(vij.rows()) < n) vij.resize(static_cast<Eigen::Index>(n), 4);
  Eigen::Matrix3d cov_m = Eigen::Matrix3d::Zero();
  double distance = 0.0;
  double sum = 0.0;
  int valid = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(idx[i]);
    const Eigen::Vector4f pt(s.x[j], s.y[j], s.z[j], 1.f);
    if (pt.head<3>() == central.head<3>()) continue;
    vij.row(valid).matrix() = (pt - central).cast<double>();
    vij(valid, 3) = 0;
    distance = radius - std::sqrt(static_cast<double>(d2[i]));  // PCL: sqrt(float) is ::sqrt(double)
    cov_m += distance * (vij.row(valid).head<3>().transpose() * vij.row(valid).head<3>());
    sum += distance;
    valid++;
  }
  auto failed = [&] {
    std::fill(out, out + 9, std::numeric_limits<float>::quiet_NaN());
    return false;
  };
  if (valid < 5) return failed();
  cov_m /= sum;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov_m);
  const double& e1c = solver.eigenvalues()[0];
  const double& e2c = solver.eigenvalues()[1];
  const double& e3c = solver.eigenvalues()[2];
  if (!std::isfinite(e1c) || !std::isfinite(e2c) || !std::isfinite(e3c)) return failed();
  if (fragile && (e2c - e1c <= 1e-9 * std::abs(e3c) || e3c - e2c <= 1e-9 * std::abs(e3c))) *fragile = true;

  Eigen::Vector4d v1 = Eigen::Vector4d::Zero();
  Eigen::Vector4d v3 = Eigen::Vector4d::Zero();
  v1.head<3>().matrix() = solver.eigenvectors().col(2);
  v3.head<3>().matrix() = solver.eigenvectors().col(0);
  int plusNormal = 0, plusTangentDirection1 = 0;
  double margin = std::numeric_limits<double>::infinity();  // smallest |vote| / |vij|^2
  for (int ne = 0; ne < valid; ne++) {
    double dp = vij.row(ne).dot(v1);
    if (dp >= 0) plusTangentDirection1++;
    const double d1 = dp;
    dp = vij.row(ne).dot(v3);
    if (dp >= 0) plusNormal++;
    if (fragile) margin = std::min(margin, std::min(d1 * d1, dp * dp) / vij.row(ne).squaredNorm());
  }
  if (fragile && margin <= 1e-18) *fragile = true;
  auto disambiguate = [&](int plus, Eigen::Vector4d& v) {
    plus = 2 * plus - valid;
    if (plus == 0) {
      if (fragile) *fragile = true;
      const int points = 5;
      const int medianIndex = valid / 2;
      for (int i = -points / 2; i <= points / 2; i++)
        if (vij.row(medianIndex - i).dot(v) > 0) plus++;
      if (plus < points / 2 + 1) v *= -1;
    } else if (plus < 0) {
      v *= -1;
    }
  };
  disambiguate(plusTangentDirection1, v1);
  disambiguate(plusNormal, v3);
  Eigen::Matrix3f rf;
  rf.row(0).matrix() = v1.head<3>().cast<float>();
  rf.row(2).matrix() = v3.head<3>().cast<float>();
  rf.row(1).matrix() = rf.row(2).cross(rf.row(0));
  for (int r = 0; r < 3; ++r)
    for (int d = 0; d < 3; ++d) out[3 * r + d] = rf(r, d);
  return true;
}

/// CIELab of every surface point, normalized as SHOTColorEstimation does
/// (L / 100, a / 120, b / 120).
struct LabSoA {
  std::vector<float> L, a, b;
};

// PCL's lookup tables of RGB2CIELAB (pcl/common/colors.h: RGB2sRGB_LUT<float, 8>,
// XYZ2LAB_LUT<float, 4000>), the same expressions. Built here, not taken from
// PCL's inline functions: instantiating those in semloc's library would
// interpose them on PCL's own (vague linkage), called by libpcl_features'
// static initialization before semloc's library is initialized.
std::array<float, 256> makeSrgbTable() {
  std::array<float, 256> lut;
  for (std::size_t i = 0; i < 256; ++i) {
    float f = static_cast<float>(i) / static_cast<float>(255);
    if (f > 0.04045)
      lut[i] = static_cast<float>(std::pow((f + static_cast<float>(0.055)) / static_cast<float>(1.055),
                                           static_cast<float>(2.4)));
    else
      lut[i] = f / static_cast<float>(12.92);
  }
  return lut;
}

std::array<float, 4000> makeXyzTable() {
  std::array<float, 4000> lut;
  for (std::size_t i = 0; i < 4000; ++i) {
    float f = static_cast<float>(i) / static_cast<float>(4000);
    if (f > static_cast<float>(0.008856))
      lut[i] = static_cast<float>(std::pow(f, (static_cast<float>(1) / static_cast<float>(3))));
    else
      lut[i] = static_cast<float>(7.87) * f + (static_cast<float>(16) / static_cast<float>(116));
  }
  return lut;
}

/// SHOTColorEstimation::RGB2CIELAB with PCL's lookup tables.
inline void rgb2cielab(const std::array<float, 256>& srgb, const std::array<float, 4000>& xyz, unsigned char R,
                       unsigned char G, unsigned char B, float& L, float& A, float& B2) {
  float fr = srgb[R];
  float fg = srgb[G];
  float fb = srgb[B];
  const float x = fr * 0.412453f + fg * 0.357580f + fb * 0.180423f;
  const float y = fr * 0.212671f + fg * 0.715160f + fb * 0.072169f;
  const float z = fr * 0.019334f + fg * 0.119193f + fb * 0.950227f;
  float vx = x / 0.95047f;
  float vy = y;
  float vz = z / 1.08883f;
  vx = xyz[int(vx * 4000)];
  vy = xyz[int(vy * 4000)];
  vz = xyz[int(vz * 4000)];
  L = 116.0f * vy - 16.0f;
  if (L > 100) L = 100.0f;
  A = 500.0f * (vx - vy);
  if (A > 120)
    A = 120.0f;
  else if (A < -120)
    A = -120.0f;
  B2 = 200.0f * (vy - vz);
  if (B2 > 120)
    B2 = 120.0f;
  else if (B2 < -120)
    B2 = -120.0f;
}

/// One keypoint's working buffers, reused across the keypoints of a task.
struct Scratch {
  std::vector<std::int32_t> idx;
  std::vector<float> d2;
  VijMatrix vij;
  std::vector<double> binShape, binColor;
};

/// PCL's interpolation of one keypoint (shape, and colour when kColor) into
/// shot (zeroed, kShapeDim [+ kColorDim] floats), then its L2 normalization.
template <bool kColor>
void describe(const PointSoA& s, const LabSoA* lab, const float c[3], const float ref_lab[3],
              const std::int32_t* idx, const float* d2, std::size_t n, double radius, const float rf[9],
              Scratch& w, float* shot) {
  const double radius3_4 = (radius * 3) / 4;
  const double radius1_4 = radius / 4;
  const double radius1_2 = radius / 2;
  const Eigen::Vector4f central(c[0], c[1], c[2], 1.f);
  const Eigen::Vector4f fx(rf[0], rf[1], rf[2], 0), fy(rf[3], rf[4], rf[5], 0), fz(rf[6], rf[7], rf[8], 0);
  // createBinDistanceShape (the surface has finite normals only)
  w.binShape.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(idx[i]);
    const Eigen::Vector4f normal_vec(s.nx[j], s.ny[j], s.nz[j], 0.f);
    double cosineDesc = normal_vec.dot(fz);
    if (cosineDesc > 1.0) cosineDesc = 1.0;
    if (cosineDesc < -1.0) cosineDesc = -1.0;
    w.binShape[i] = ((1.0 + cosineDesc) * kShapeBins) / 2;
  }
  if constexpr (kColor) {
    w.binColor.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto j = static_cast<std::size_t>(idx[i]);
      const float L = lab->L[j], a = lab->a[j], b = lab->b[j];
      double colorDistance =
          (std::fabs(ref_lab[0] - L) + ((std::fabs(ref_lab[1] - a) + std::fabs(ref_lab[2] - b)) / 2)) / 3;
      if (colorDistance > 1.0) colorDistance = 1.0;
      if (colorDistance < 0.0) colorDistance = 0.0;
      w.binColor[i] = colorDistance * kColorBins;
    }
  }
  constexpr int kNs = kShapeBins + 1;
  constexpr int kNc = kColorBins + 1;
  constexpr int stride = kShapeDim;  // shapeToColorStride
  for (std::size_t i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(idx[i]);
    Eigen::Vector4f delta = Eigen::Vector4f(s.x[j], s.y[j], s.z[j], 1.f) - central;
    delta[3] = 0;
    const double distance = std::sqrt(static_cast<double>(d2[i]));
    if (zeroDistance(distance)) continue;
    double xInFeatRef = delta.dot(fx);
    double yInFeatRef = delta.dot(fy);
    double zInFeatRef = delta.dot(fz);
    if (std::abs(yInFeatRef) < 1E-30) yInFeatRef = 0;
    if (std::abs(xInFeatRef) < 1E-30) xInFeatRef = 0;
    if (std::abs(zInFeatRef) < 1E-30) zInFeatRef = 0;
    const unsigned char bit4 = ((yInFeatRef > 0) || ((yInFeatRef == 0.0) && (xInFeatRef < 0))) ? 1 : 0;
    const auto bit3 =
        static_cast<unsigned char>(((xInFeatRef > 0) || ((xInFeatRef == 0.0) && (yInFeatRef > 0))) ? !bit4 : bit4);
    int desc_index = (bit4 << 3) + (bit3 << 2);
    desc_index = desc_index << 1;
    if ((xInFeatRef * yInFeatRef > 0) || (xInFeatRef == 0.0))
      desc_index += (std::abs(xInFeatRef) >= std::abs(yInFeatRef)) ? 0 : 4;
    else
      desc_index += (std::abs(xInFeatRef) > std::abs(yInFeatRef)) ? 4 : 0;
    desc_index += zInFeatRef > 0 ? 1 : 0;
    desc_index += (distance > radius1_2) ? 2 : 0;

    const int ss = static_cast<int>(std::floor(w.binShape[i] + 0.5));
    const int vs = desc_index * kNs;
    w.binShape[i] -= ss;
    const double bs = w.binShape[i];
    double ws = (1 - std::abs(bs));
    if (bs > 0)
      shot[vs + ((ss + 1) % kShapeBins)] += static_cast<float>(bs);
    else
      shot[vs + ((ss - 1 + kShapeBins) % kShapeBins)] -= static_cast<float>(bs);
    int sc = 0, vc = 0;
    double bc = 0, wc = 0;
    if constexpr (kColor) {
      sc = static_cast<int>(std::floor(w.binColor[i] + 0.5));
      vc = stride + desc_index * kNc;
      w.binColor[i] -= sc;
      bc = w.binColor[i];
      wc = (1 - std::abs(bc));
      if (bc > 0)
        shot[vc + ((sc + 1) % kColorBins)] += static_cast<float>(bc);
      else
        shot[vc + ((sc - 1 + kColorBins) % kColorBins)] -= static_cast<float>(bc);
    }
    // a vote of +v (or -v) for the neighbouring volume `vol`, in both channels
    auto add = [&](int vol, float v) {
      shot[vol * kNs + ss] += v;
      if constexpr (kColor) shot[stride + vol * kNc + sc] += v;
    };
    auto sub = [&](int vol, float v) {
      shot[vol * kNs + ss] -= v;
      if constexpr (kColor) shot[stride + vol * kNc + sc] -= v;
    };
    auto weight = [&](double v) {
      ws += v;
      if constexpr (kColor) wc += v;
    };
    // distance (adjacent shells)
    if (distance > radius1_2) {
      const double radiusDistance = (distance - radius3_4) / radius1_2;
      if (distance > radius3_4) {
        weight(1 - radiusDistance);
      } else {
        weight(1 + radiusDistance);
        sub(desc_index - 2, static_cast<float>(radiusDistance));
      }
    } else {
      const double radiusDistance = (distance - radius1_4) / radius1_2;
      if (distance < radius1_4) {
        weight(1 + radiusDistance);
      } else {
        weight(1 - radiusDistance);
        add(desc_index + 2, static_cast<float>(radiusDistance));
      }
    }
    // inclination (adjacent vertical volumes)
    double inclinationCos = zInFeatRef / distance;
    if (inclinationCos < -1.0) inclinationCos = -1.0;
    if (inclinationCos > 1.0) inclinationCos = 1.0;
    const double inclination = fastAcos(inclinationCos);
    if (inclination > kRad90 || (std::abs(inclination - kRad90) < 1e-30 && zInFeatRef <= 0)) {
      const double inclinationDistance = (inclination - kRad135) / kRad90;
      if (inclination > kRad135) {
        weight(1 - inclinationDistance);
      } else {
        weight(1 + inclinationDistance);
        sub(desc_index + 1, static_cast<float>(inclinationDistance));
      }
    } else {
      const double inclinationDistance = (inclination - kRad45) / kRad90;
      if (inclination < kRad45) {
        weight(1 + inclinationDistance);
      } else {
        weight(1 - inclinationDistance);
        add(desc_index - 1, static_cast<float>(inclinationDistance));
      }
    }
    // azimuth (adjacent horizontal volumes)
    if (yInFeatRef != 0.0 || xInFeatRef != 0.0) {
      const double azimuth = fastAtan2(yInFeatRef, xInFeatRef);
      const int sel = desc_index >> 2;
      const double angularSectorSpan = kRad45;
      const double angularSectorStart = -kRadPi78;
      double azimuthDistance = (azimuth - (angularSectorStart + angularSectorSpan * sel)) / angularSectorSpan;
      azimuthDistance = (std::max)(-0.5, std::min(azimuthDistance, 0.5));
      if (azimuthDistance > 0) {
        weight(1 - azimuthDistance);
        add((desc_index + 4) % kMaxAngular, static_cast<float>(azimuthDistance));
      } else {
        weight(1 + azimuthDistance);
        sub((desc_index - 4 + kMaxAngular) % kMaxAngular, static_cast<float>(azimuthDistance));
      }
    }
    shot[vs + ss] += static_cast<float>(ws);
    if constexpr (kColor) shot[vc + sc] += static_cast<float>(wc);
  }
  // normalizeHistogram
  constexpr int dim = kColor ? kShapeDim + kColorDim : kShapeDim;
  double acc_norm = 0;
  for (int k = 0; k < dim; k++) acc_norm += shot[k] * shot[k];
  acc_norm = std::sqrt(acc_norm);
  for (int k = 0; k < dim; k++) shot[k] /= static_cast<float>(acc_norm);
}

template <bool kColor>
FeatureOutput nativeShotImpl(const FeatureInput& in, double radius, double voxel, long long min_nn) {
  constexpr int kDim = kColor ? kShapeDim + kColorDim : kShapeDim;
  FeatureOutput out;
  const std::size_t nk = in.keypoints.size();
  if (nk == 0) return out;
  const PointSoA soa = surfaceSoA(in.frame, in.normals, voxel);
  const RadiusGrid grid(soa.x.data(), soa.y.data(), soa.z.data(), soa.size(), radius);
  LabSoA lab;
  static const std::array<float, 256> srgb = makeSrgbTable();  // built once, before any task
  static const std::array<float, 4000> xyz = makeXyzTable();
  if constexpr (kColor) {
    for (auto* v : {&lab.L, &lab.a, &lab.b}) v->resize(soa.size());
    parallelBlocks(soa.size(), 1 << 14, [&](std::size_t a, std::size_t b) {
      for (std::size_t i = a; i < b; ++i) {
        float L, A, B;
        rgb2cielab(srgb, xyz, soa.r[i], soa.g[i], soa.b[i], L, A, B);
        lab.L[i] = L / 100.0f;
        lab.a[i] = A / 120.0f;
        lab.b[i] = B / 120.0f;
      }
    });
  }
  const Cloud& frame = *in.frame.cloud;
  const auto need = static_cast<std::size_t>(std::max<long long>(min_nn, 1));
  // Row k of out.values is keypoint k's descriptor until the compaction
  // below; keep[k]: described and finite (PCL's NaN cases are dropped).
  std::vector<char> keep(nk, 0);
  out.values.resize(nk * kDim);
  // Keypoint k into row k. nearest >= 0: the surface point whose colour is
  // the reference (else its frame point's, or the nearest within the radius).
  // Returns false when the nearest surface point is tied (equal distances):
  // FLANN's kd-tree then picks one by its own traversal, done below.
  auto one = [&](std::size_t k, Scratch& w, std::int64_t nearest) {
    const float* q = &in.keypoints.xyz[3 * k];
    if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]))) return true;
    w.idx.clear();
    w.d2.clear();
    const std::size_t n = grid.search(q[0], q[1], q[2], w.idx, w.d2);
    if (n < need) return true;
    float* shot = &out.values[k * kDim];
    float rf[9];
    if (n < 5) return true;  // PCL: NaN
    float ref_lab[3] = {0, 0, 0};
    if constexpr (kColor) {
      const auto fi = in.keypoints.index[k];
      unsigned char R, G, B;
      if (fi >= 0 && static_cast<std::size_t>(fi) < frame.size()) {
        const auto& p = frame[static_cast<std::size_t>(fi)];
        R = p.r, G = p.g, B = p.b;
      } else {
        std::size_t j = static_cast<std::size_t>(nearest);
        if (nearest < 0) {
          std::size_t best = 0, ties = 0;
          for (std::size_t i = 1; i < n; ++i) {
            if (w.d2[i] < w.d2[best])
              best = i, ties = 0;
            else if (w.d2[i] == w.d2[best])
              ++ties;
          }
          if (ties) return false;
          j = static_cast<std::size_t>(w.idx[best]);
        }
        R = soa.r[j], G = soa.g[j], B = soa.b[j];
      }
      float L, A, Bb;
      rgb2cielab(srgb, xyz, R, G, B, L, A, Bb);
      ref_lab[0] = L / 100.0f;
      ref_lab[1] = A / 120.0f;
      ref_lab[2] = Bb / 120.0f;
    }
    // The neighbours in the grid's order: the frame is redone in FLANN's
    // order where that order could matter (fragile); elsewhere the order
    // only moves the float sums of a bin by rounding.
    bool fragile = false;
    bool ok = referenceFrame(soa, q, w.idx.data(), w.d2.data(), n, radius, w.vij, rf, &fragile);
    if (fragile) {
      RadiusGrid::sortFlann(w.idx, w.d2);
      ok = referenceFrame(soa, q, w.idx.data(), w.d2.data(), n, radius, w.vij, rf);
    }
    if (!ok) return true;  // PCL: NaN
    describe<kColor>(soa, &lab, q, ref_lab, w.idx.data(), w.d2.data(), n, radius, rf, w, shot);
    keep[k] = allFinite(shot, kDim);  // an empty histogram normalizes to NaN
    return true;
  };
  std::vector<char> tied(nk, 0);
  parallelBlocks(nk, 16, [&](std::size_t a, std::size_t b) {
    Scratch w;
    for (std::size_t k = a; k < b; ++k) tied[k] = !one(k, w, -1);
  });
  std::vector<std::size_t> redo;
  for (std::size_t k = 0; k < nk; ++k)
    if (tied[k]) redo.push_back(k);
  if (!redo.empty()) {  // rare: keypoints off the cloud, equidistant from two surface points
    const Surface surface = makeSurface(in.frame, in.normals, voxel);  // its cloud[i] is soa's point i
    parallelBlocks(redo.size(), 16, [&](std::size_t a, std::size_t b) {
      Scratch w;
      pcl::Indices nn(1);
      std::vector<float> d(1);
      for (std::size_t r = a; r < b; ++r) {
        const std::size_t k = redo[r];
        PointT p;
        p.x = in.keypoints.xyz[3 * k], p.y = in.keypoints.xyz[3 * k + 1], p.z = in.keypoints.xyz[3 * k + 2];
        if (surface.tree->nearestKSearch(p, 1, nn, d) > 0) one(k, w, nn[0]);
      }
    });
  }
  std::size_t m = 0;  // rows kept so far: moved down in place
  for (std::size_t k = 0; k < nk; ++k) {
    if (!keep[k]) {
      ++out.dropped;
      continue;
    }
    if (m != k) std::memmove(&out.values[m * kDim], &out.values[k * kDim], kDim * sizeof(float));
    out.keypoint.push_back(static_cast<std::int64_t>(k));
    ++m;
  }
  out.values.resize(m * kDim);
  return out;
}

}  // namespace

double shotAtan2(double y, double x) { return fastAtan2(y, x); }
double shotAcos(double c) { return fastAcos(c); }

bool shotReferenceFrame(const PointSoA& soa, const float c[3], const std::int32_t* idx, const float* d2,
                        std::size_t n, double radius, float rf[9]) {
  VijMatrix vij;
  return referenceFrame(soa, c, idx, d2, n, radius, vij, rf);
}

FeatureOutput nativeShot(const FeatureInput& in, double radius, double voxel, long long min_nn) {
  return nativeShotImpl<false>(in, radius, voxel, min_nn);
}

FeatureOutput nativeShotColor(const FeatureInput& in, double radius, double voxel, long long min_nn) {
  return nativeShotImpl<true>(in, radius, voxel, min_nn);
}

}  // namespace semloc
