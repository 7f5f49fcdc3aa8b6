#include "semloc/kmeans.hpp"

#include "semloc/parallel.hpp"

// the products run inside parallel blocks already: no threads of Eigen's own
#define EIGEN_DONT_PARALLELIZE
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "semloc/error.hpp"

namespace semloc {

namespace {

// Squared L2 distance in 8 independent lanes, summed in a fixed order: the
// compiler vectorizes it without -ffast-math, and the result does not depend
// on anything but the two vectors.
inline float sqdist(const float* a, const float* b, std::size_t dim) {
  float acc[8] = {0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f};
  std::size_t j = 0;
  for (; j + 8 <= dim; j += 8)
    for (std::size_t l = 0; l < 8; ++l) {
      const float d = a[j + l] - b[j + l];
      acc[l] += d * d;
    }
  float tail = 0.f;
  for (; j < dim; ++j) {
    const float d = a[j] - b[j];
    tail += d * d;
  }
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7])) + tail;
}

constexpr std::size_t kBlock = 2048;  // fixed reduction blocks: results independent of threads
constexpr std::size_t kRows = 512;    // rows per matrix product (all the centroids at once)
// up to this dimension the seeding computes every candidate's sqdist directly
// (the products of a few candidates cost about as much, plus their rechecks)
constexpr std::size_t kDirectSeedDim = 64;
constexpr std::size_t kKeepCentred = std::size_t(1) << 25;  // floats: k-means keeps a centred copy of the sample up to this

// Uniform double in [0,1) from a 64-bit engine, identical on every platform
// (std::uniform_real_distribution is not specified bit-exactly).
double uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

// ---- distances by matrix products, made exact
//
// For a row x and a reference row c, both centred on a common float vector m
// (x' = fl(x - m), c' = fl(c - m)), the estimate ‖x'‖² + ‖c'‖² - 2 x'·c' (the
// dot product by the matrix product, everything in float) differs from the
// exact sqdist(x, c) by at most
//   γ_d N       the dot product: |error| ≤ γ_d Σ|x'c'| ≤ γ_d N / 2, times 2,
//   + γ_d N     the two squared norms,
//   + 4u N      the rounding of the centring,
//   + 2γ_{d+4} N  sqdist's own rounding (its value is at most 2N),
//   + 10u N     the float arithmetic combining them and comparing,
// with N = ‖x'‖² + ‖c'‖², u = 2^-24, γ_n = n u / (1 - n u): about (4d + 24) u N.
// The bound used is twice that and never below 1e-4 N, plus an absolute term
// for underflow. Every centroid whose estimate is within the bounds of the
// best one is checked with sqdist, in index order, so the result is exactly
// the scan's (nearestCentroid), whatever the rounding of the product.
constexpr double kHuge = 1e30;  // squared norms beyond this fall back to the exact scan
double relBound(std::size_t dim) { return std::max(1e-4, 2.0 * (4.0 * double(dim) + 24.0) * 0x1.0p-24); }
double absBound(std::size_t dim) { return double(dim + 8) * double(std::numeric_limits<float>::min()); }

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// out = fl(x - m); returns ‖out‖², summed in float like sqdist (8 fixed lanes)
double centre(const float* __restrict x, const float* __restrict m, std::size_t dim, float* __restrict out) {
  float acc[8] = {0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f};
  std::size_t j = 0;
  for (; j + 8 <= dim; j += 8)
    for (std::size_t l = 0; l < 8; ++l) {
      out[j + l] = x[j + l] - m[j + l];
      acc[l] += out[j + l] * out[j + l];
    }
  float tail = 0.f;
  for (; j < dim; ++j) {
    out[j] = x[j] - m[j];
    tail += out[j] * out[j];
  }
  return double(((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7])) + tail);
}

// Centroids (or seeding candidates), centred on m, ready for the products.
struct Reference {
  const float* rows = nullptr;  // k x dim as given: the exact distances use these
  std::size_t k = 0;
  std::vector<float> centred;   // k x dim
  std::vector<double> norm;     // ‖centred row‖²
  std::vector<float> normf, rnorm;  // the same in float, and relBound * it
  bool finite = true;           // every norm finite and below kHuge, else: exact scan
};

Reference makeReference(const float* rows, std::size_t k, std::size_t dim, const float* m) {
  Reference r;
  r.rows = rows;
  r.k = k;
  r.centred.resize(k * dim);
  r.norm.resize(k);
  r.normf.resize(k);
  r.rnorm.resize(k);
  const double rel = relBound(dim);
  for (std::size_t c = 0; c < k; ++c) {
    r.norm[c] = centre(rows + c * dim, m, dim, r.centred.data() + c * dim);
    if (!(r.norm[c] < kHuge)) r.finite = false;  // also NaN
    r.normf[c] = static_cast<float>(r.finite ? r.norm[c] : 0.0);
    r.rnorm[c] = static_cast<float>(rel * double(r.normf[c]));
  }
  return r;
}

struct Scratch {
  std::vector<float> xc, p;
  std::vector<double> nx;
  const double* nxp = nullptr;  // the rows' squared norms: nx.data(), or the precomputed ones
};

// Rows already centred on m, with their squared norms (centre()), when the
// caller keeps them: products() then reads them instead of centring again.
struct Centred {
  const float* xc = nullptr;
  const double* nx = nullptr;
};

// s.nxp = the rows' centred squared norms, s.p = rows x ref.k dot products of
// the centred rows (centred here into s.xc unless pre gives them)
void products(const float* x, std::size_t rows, const Reference& ref, const float* m, std::size_t dim, Scratch& s,
              Centred pre = {}) {
  s.p.resize(rows * ref.k);
  const float* xc = pre.xc;
  if (xc) {
    s.nxp = pre.nx;
  } else {
    s.xc.resize(rows * dim);
    s.nx.resize(rows);
    for (std::size_t i = 0; i < rows; ++i) s.nx[i] = centre(x + i * dim, m, dim, s.xc.data() + i * dim);
    xc = s.xc.data();
    s.nxp = s.nx.data();
  }
  Eigen::Map<const RowMat> X(xc, Eigen::Index(rows), Eigen::Index(dim));
  Eigen::Map<const RowMat> C(ref.centred.data(), Eigen::Index(ref.k), Eigen::Index(dim));
  Eigen::Map<RowMat> P(s.p.data(), Eigen::Index(rows), Eigen::Index(ref.k));
  P.noalias() = X * C.transpose();
}

// v[c] = nc[c] - 2 v[c], in place; returns the minimum of v[c] + rn[c]
// (Eigen's reductions, vectorized; the minimum does not depend on the order)
float combine(float* v, const float* nc, const float* rn, std::size_t k) {
  Eigen::Map<Eigen::ArrayXf> V(v, Eigen::Index(k));
  Eigen::Map<const Eigen::ArrayXf> NC(nc, Eigen::Index(k)), RN(rn, Eigen::Index(k));
  V = NC - 2.f * V;
  return (V + RN).minCoeff();
}

// how many c have v[c] - rn[c] <= thr
std::size_t countBelow(const float* __restrict v, const float* __restrict rn, std::size_t k, float thr) {
  std::uint32_t n = 0;
  for (std::size_t c = 0; c < k; ++c) n += (v[c] - rn[c] <= thr) ? 1u : 0u;
  return n;
}

// The two smallest v[c] - rn[c] over the c above thr, and the index of the
// smallest (+inf and k if none)
struct Above {
  float lo1 = std::numeric_limits<float>::infinity(), lo2 = std::numeric_limits<float>::infinity();
  std::size_t at = 0;
};
Above minAbove(const float* __restrict v, const float* __restrict rn, std::size_t k, float thr) {
  Above r;
  r.at = k;
  for (std::size_t c = 0; c < k; ++c) {
    const float lo = v[c] - rn[c];
    if (!(lo > thr)) continue;
    if (lo < r.lo1) {
      r.lo2 = r.lo1;
      r.lo1 = lo;
      r.at = c;
    } else if (lo < r.lo2) {
      r.lo2 = lo;
    }
  }
  return r;
}

// What the k-means bounds need besides the label: a second centroid, a lower
// bound of its sqdist, and a lower bound of sqdist over all the others (0
// when unknown; the second is then the label itself).
struct Runner {
  std::uint32_t* label2;
  double* second;
  double* rest;
};

// The exact scan (nearestCentroid) of every row: centroids the products
// cannot bound (a norm not finite or beyond kHuge), or none.
void assignRowsExactly(const float* x, std::size_t rows, const Reference& ref, std::size_t dim,
                       std::uint32_t* labels, float* dist2, const Runner* run) {
  for (std::size_t i = 0; i < rows; ++i) {
    float d;
    labels[i] = nearestCentroid(x + i * dim, ref.rows, ref.k, dim, &d);
    if (dist2) dist2[i] = d;
    if (run) {
      run->label2[i] = labels[i];
      run->second[i] = run->rest[i] = 0.0;
    }
  }
}

// The scan of one row's candidates (the c with v[c] - rn[c] <= thr; all
// when there are none, which cannot happen), in index order with the scan's
// tie rule: the nearest, and the second and third exact distances.
struct CandidateScan {
  std::uint32_t best = 0, second = 0;
  float bd = std::numeric_limits<float>::infinity(), sd = bd, td = bd;
};

CandidateScan scanCandidates(const float* xi, const Reference& ref, std::size_t dim, const float* v, const float* rn,
                             float thr, std::size_t candidates) {
  CandidateScan s;
  if (candidates == 1) {
    std::size_t c = 0;
    while (!(v[c] - rn[c] <= thr)) ++c;
    s.best = static_cast<std::uint32_t>(c);
    s.bd = sqdist(xi, ref.rows + c * dim, dim);
    return s;
  }
  for (std::size_t c = 0; c < ref.k; ++c)
    if (candidates == 0 || v[c] - rn[c] <= thr) {
      const float d = sqdist(xi, ref.rows + c * dim, dim);
      if (d < s.bd) {
        s.td = s.sd;
        s.sd = s.bd;
        s.second = s.best;
        s.bd = d;
        s.best = static_cast<std::uint32_t>(c);
      } else if (d < s.sd) {
        s.td = s.sd;
        s.sd = d;
        s.second = static_cast<std::uint32_t>(c);
      } else {
        s.td = std::min(s.td, d);
      }
    }
  return s;
}

// One row's runner-up for the k-means bounds, from the exact distances of
// the candidates and the bounds of the others: sqdist ≥ ‖x'‖² + v_c - rn_c - e.
struct RowRunner {
  std::uint32_t label2 = 0;
  double second = 0.0, rest = 0.0;
};

RowRunner runnerUp(const CandidateScan& sc, const float* v, const float* rn, std::size_t k, float thr, double nx,
                   double share, std::size_t candidates) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  RowRunner r;
  const Above ab = minAbove(v, rn, k, thr);
  const double lo1 = std::isfinite(ab.lo1) ? nx + double(ab.lo1) - share : inf;
  const double lo2 = std::isfinite(ab.lo2) ? nx + double(ab.lo2) - share : inf;
  if (candidates >= 2) {  // runner-up: the second candidate
    r.label2 = sc.second;
    r.second = double(sc.sd);
    r.rest = std::min(double(sc.td), lo1);
  } else if (ab.at < k) {  // the nearest by the bounds
    r.label2 = static_cast<std::uint32_t>(ab.at);
    r.second = lo1;
    r.rest = lo2;
  } else {  // k == 1
    r.label2 = sc.best;
    r.second = r.rest = inf;
  }
  if (!(r.second >= 0.0)) r.second = 0.0;  // also NaN
  if (!(r.rest >= 0.0)) r.rest = 0.0;
  return r;
}

// nearestCentroid for rows x[0..rows) against ref, serially, exactly. With
// `run`, also the runners-up bounds (from the exact distances of the
// candidates and the bounds of the others).
void assignRows(const float* x, std::size_t rows, const Reference& ref, const float* m, std::size_t dim,
                std::uint32_t* labels, float* dist2, Scratch& s, const Runner* run = nullptr, Centred pre = {}) {
  const std::size_t k = ref.k;
  if (!ref.finite || k == 0) return assignRowsExactly(x, rows, ref, dim, labels, dist2, run);
  const double rel = relBound(dim), abs = absBound(dim);
  const float* nc = ref.normf.data();
  const float* rn = ref.rnorm.data();
  for (std::size_t r0 = 0; r0 < rows; r0 += kRows) {
    const std::size_t b = std::min(kRows, rows - r0);
    products(x + r0 * dim, b, ref, m, dim, s, pre.xc ? Centred{pre.xc + r0 * dim, pre.nx + r0} : Centred{});
    for (std::size_t i = 0; i < b; ++i) {
      const float* xi = x + (r0 + i) * dim;
      std::uint32_t best = 0, l2 = 0;
      float bd;
      double sec = 0.0, rst = 0.0;
      if (!(s.nxp[i] < kHuge)) {
        best = l2 = nearestCentroid(xi, ref.rows, k, dim, &bd);
      } else {
        // v_c = ‖c'‖² - 2 x'·c' estimates sqdist(x, c) - ‖x'‖² within
        // ±(rn_c + the row's share e): the nearest centroid is among those
        // with v_c - rn_c ≤ min over c of (v_c + rn_c) + 2e
        float* v = s.p.data() + i * k;
        const float minhi = combine(v, nc, rn, k);
        const double share = rel * s.nxp[i] + abs;
        const float thr = static_cast<float>(double(minhi) + 2.0 * share);
        const std::size_t candidates = countBelow(v, rn, k, thr);
        const CandidateScan sc = scanCandidates(xi, ref, dim, v, rn, thr, candidates);
        best = l2 = sc.best;
        bd = sc.bd;
        if (run && candidates > 0) {
          const RowRunner rr = runnerUp(sc, v, rn, k, thr, s.nxp[i], share, candidates);
          l2 = rr.label2;
          sec = rr.second;
          rst = rr.rest;
        }
      }
      labels[r0 + i] = best;
      if (dist2) dist2[r0 + i] = bd;
      if (run) {
        run->label2[r0 + i] = l2;
        run->second[r0 + i] = sec;
        run->rest[r0 + i] = rst;
      }
    }
  }
}

// The mean of n rows, in double, rounded to float (the centre of the products).
std::vector<float> meanRow(const float* x, std::size_t n, std::size_t dim, std::vector<double>* sum_out = nullptr) {
  std::vector<double> sum(dim, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < dim; ++j) sum[j] += x[i * dim + j];
  std::vector<float> m(dim, 0.f);
  if (n > 0)
    for (std::size_t j = 0; j < dim; ++j) {
      sum[j] /= double(n);
      m[j] = static_cast<float>(sum[j]);
    }
  if (sum_out) *sum_out = std::move(sum);
  return m;
}

[[maybe_unused]] const bool eigen_ready = (Eigen::initParallel(), true);  // Eigen's cache sizes, before any thread asks

}  // namespace

SelectionSampler::SelectionSampler(std::uint64_t total, std::uint64_t want, std::uint64_t seed)
    : total_(total), want_(std::min(want, total)), state_(seed ^ 0x9E3779B97F4A7C15ull) {}

bool SelectionSampler::take() {
  if (seen_ >= total_) return false;
  // splitmix64: a counter-based stream, identical on every platform
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  const double u = double(z >> 11) * 0x1.0p-53;
  const bool yes = double(total_ - seen_) * u < double(want_ - taken_);
  ++seen_;
  taken_ += yes;
  return yes;
}

std::uint32_t nearestCentroid(const float* x, const float* c, std::size_t k, std::size_t dim, float* dist2) {
  std::uint32_t best = 0;
  float bd = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < k; ++i) {
    float d = sqdist(x, c + i * dim, dim);
    if (d < bd) {
      bd = d;
      best = static_cast<std::uint32_t>(i);
    }
  }
  if (dist2) *dist2 = bd;
  return best;
}

void assignNearest(const float* x, std::size_t n, const float* centroids, std::size_t k, std::size_t dim,
                   std::uint32_t* labels, float* dist2) {
  if (n == 0) return;
  const auto m = meanRow(centroids, k, dim);
  const Reference ref = makeReference(centroids, k, dim, m.data());
  parallelBlocks(n, kRows, [&](std::size_t b, std::size_t e) {
    thread_local Scratch s;  // buffers only: every value is written before it is read
    assignRows(x + b * dim, e - b, ref, m.data(), dim, labels + b, dist2 ? dist2 + b : nullptr, s);
  });
}

namespace {

// ---- the phases of kmeans(), in the order it runs them

/// The Hamerly bounds' arithmetic: the relative (eps) and absolute (abs)
/// rounding of sqdist, and the rounding of the bounds' own double arithmetic.
struct BoundsMath {
  double abs = 0, eps = 0;
  static constexpr double up = 1.0 + 1e-12, down = 1.0 - 1e-12;
  double upperOf(float f) const { return std::sqrt((double(f) + abs) / (1.0 - eps)) * up; }
  double lowerOf(double f) const { return f > abs ? std::sqrt((f - abs) / (1.0 + eps)) * down : 0.0; }
  bool decided(double u, double l) const {
    return u * u * (1.0 + eps + 1e-12) + 2.0 * abs < l * l * (1.0 - eps - 1e-12);  // false for NaN
  }
};

/// The three largest centroid moves of the last update: what the lower bounds lose.
struct TopMoves {
  std::size_t k = 0;
  std::size_t top[3] = {0, 0, 0};
  double mtop[3] = {0, 0, 0};
  // the largest move of a centroid but a and b
  double except(std::uint32_t a, std::uint32_t b) const {
    for (int q = 0; q < 3; ++q)
      if (top[q] != a && top[q] != b) return top[q] == k ? 0.0 : mtop[q];
    return 0.0;
  }
};

/// One block's label changes during a pass: the clusters a label entered or
/// left (dirt, k flags) and how many labels changed.
struct BlockLabels {
  std::uint32_t* labels;
  char* dirt;
  bool first_pass;
  std::uint64_t changed = 0;
  void relabel(std::size_t i, std::uint32_t to) {
    if (!first_pass && to != labels[i]) {
      dirt[labels[i]] = 1;
      ++changed;
    }
    dirt[to] = 1;
    labels[i] = to;
  }
};

/// Per-thread buffers of a block's reassignment.
struct QueueScratch {
  Scratch sc;
  std::vector<std::uint32_t> queue, qlabel, qlabel2;
  std::vector<float> qx, qxc, qd;
  std::vector<double> qnx, qsec, qrest;
};

/// One k-means run: the sample, the seeding's and Lloyd's state.
class KMeansRun {
 public:
  KMeansRun(const float* all, std::size_t n_all, std::size_t dim, const KMeansOptions& o);
  void seedPlusPlus(std::mt19937_64& rng);
  void lloyd();
  KMeansResult finish();

 private:
  const float* row(std::size_t i) const { return data_ + i * dim_; }
  static std::size_t blockOf(std::size_t b) { return b / kBlock; }
  Centred centredAt(std::size_t i) const {
    return xc_.empty() ? Centred{} : Centred{xc_.data() + i * dim_, nx_.data() + i};
  }
  // sampling and the sample's statistics
  void sampleRows(const float* all, std::size_t n_all);
  void measureSpread();
  void centreSample();
  // seeding
  void drawCandidates(std::mt19937_64& rng, std::size_t trials, std::vector<double>& cum, std::vector<std::size_t>& ids);
  void reachOfCandidates(std::size_t c, std::size_t T, const std::vector<float>& trial_rows);
  double seedThreshold(float d2) const { return (bm_.upperOf(d2) * (1.0 + sg_) + sh_) * (1.0 + 1e-9); }
  void candidatePotentials(std::size_t c, const std::vector<std::size_t>& ids, std::vector<float>& trial_rows,
                           std::vector<double>& bpot);
  void addSeed(std::size_t c, const float* centroid, std::size_t t);
  std::size_t bestCandidate(std::size_t T, const std::vector<double>& bpot) const;
  // Lloyd
  void allocateLloyd();
  TopMoves topMoves() const;
  void halfSeparations();
  void assignBlock(std::uint32_t it, const Reference& ref, const TopMoves& moves, std::size_t b0, std::size_t b1,
                   std::vector<char>& bskipped);
  void screenBlock(const TopMoves& moves, std::size_t b0, std::size_t b1, BlockLabels& bl,
                   std::vector<std::uint32_t>& queue, std::vector<char>& bskipped);
  void reassignQueued(const Reference& ref, std::size_t b0, std::size_t b1, BlockLabels& bl, QueueScratch& t);
  void blockSums(std::size_t b, std::size_t b0, std::size_t b1, const char* dirt);
  std::uint64_t reduceTotals();
  void moveCentroids();
  std::size_t farthestFree(std::vector<char>& taken);
  void refreshD2();

  const std::size_t dim_, k_;
  const KMeansOptions& o_;
  std::size_t n_ = 0, blocks_ = 0;
  std::vector<float> picked_;
  const float* data_ = nullptr;
  KMeansResult r_;
  std::vector<double> mu_;
  std::vector<float> mean_;
  double shift_tol_ = 0, rel_ = 0;
  BoundsMath bm_;
  std::vector<float> d2_;
  // the seeding's bounds: a seed whose sqdist is d2 (the nearest so far); the
  // distance from that seed beyond which a candidate provably leaves d2 as it
  // is (sthr, about twice the real distance to it); for the step's candidates
  // t and seeds a, the real distance from below (cdist, T x c)
  std::vector<std::uint32_t> slabel_;
  std::vector<double> sthr_, cdist_;
  double sg_ = 0, sh_ = 0;  // sthr = (u (1 + g) + h)(1 + 1e-9), u the real distance to the seed from above
  std::vector<float> xc_;
  std::vector<double> nx_;
  // Lloyd's state
  std::vector<double> bsum_, binert_;
  std::vector<std::uint64_t> bcount_;
  std::vector<char> bdirty_;
  std::vector<std::uint64_t> bchanged_;
  std::vector<std::uint32_t> labels_;
  std::vector<std::uint32_t> label2_;  // a runner-up centroid of each point
  std::vector<double> ub_, lb_, lb2_, half_;
  std::vector<double> sum_, move_;  // move: the last shift of each centroid, real distance
  std::vector<std::uint64_t> count_;
  std::vector<char> dirty_;
  bool d2_exact_ = true;  // d2[i] = sqdist to labels[i]'s current centroid for every i
  double shift_ = std::numeric_limits<double>::infinity();
};

KMeansRun::KMeansRun(const float* all, std::size_t n_all, std::size_t dim, const KMeansOptions& o)
    : dim_(dim), k_(o.k), o_(o) {
  sampleRows(all, n_all);
  r_.samples = n_;
  r_.centroids.assign(k_ * dim_, 0.f);
  measureSpread();
  blocks_ = (n_ + kBlock - 1) / kBlock;
}

// seeded subsample, kept in input order (no copy when every row is used)
void KMeansRun::sampleRows(const float* all, std::size_t n_all) {
  n_ = n_all;
  data_ = all;
  if (o_.max_samples > 0 && n_all > o_.max_samples) {
    n_ = o_.max_samples;
    picked_.reserve(n_ * dim_);
    SelectionSampler sampler(n_all, n_, o_.seed);
    for (std::size_t i = 0; i < n_all; ++i)
      if (sampler.take()) picked_.insert(picked_.end(), all + i * dim_, all + (i + 1) * dim_);
    data_ = picked_.data();
  }
}

// the data's mean (the centre of the products) and the tolerance's scale:
// the mean over the dimensions of the per-dimension variance
void KMeansRun::measureSpread() {
  mean_ = meanRow(data_, n_, dim_, &mu_);
  double var = 0;
  std::vector<double> v(dim_, 0.0);
  for (std::size_t i = 0; i < n_; ++i)
    for (std::size_t j = 0; j < dim_; ++j) {
      const double d = double(row(i)[j]) - mu_[j];
      v[j] += d * d;
    }
  for (std::size_t j = 0; j < dim_; ++j) var += v[j] / double(n_);
  var /= double(std::max<std::size_t>(dim_, 1));
  shift_tol_ = o_.tolerance * var;
}

// the rows centred on the mean once (with their squared norms) for the k
// steps of the seeding and the passes, unless that copy of the sample would be large
void KMeansRun::centreSample() {
  if (n_ * dim_ > kKeepCentred) return;
  xc_.resize(n_ * dim_);
  nx_.resize(n_);
  parallelBlocks(n_, kBlock, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t i = b0; i < b1; ++i) nx_[i] = centre(row(i), mean_.data(), dim_, xc_.data() + i * dim_);
  });
}

// ---- greedy k-means++ seeding (Arthur & Vassilvitskii; scikit-learn's
// variant): each step draws 2 + floor(ln k) candidates with probability
// proportional to D² and keeps the one that leaves the smallest potential.
// Every D² is an exact sqdist; what skips a distance only proves that it
// cannot lower the point's D², so the potentials (summed in point order per
// block, whatever is skipped) and the seeds are the plain algorithm's, bit
// for bit. Two proofs: the triangle inequality (a point is nearer its seed a
// than a candidate t when ‖t - a‖ ≥ 2 ‖x - a‖, with the rounding of sqdist
// accounted for: sthr), which at large k leaves mostly the points near the
// candidate; then, above kDirectSeedDim, a lower bound from the matrix
// products, when many distances are left.
void KMeansRun::seedPlusPlus(std::mt19937_64& rng) {
  d2_.resize(n_);
  const std::size_t first = static_cast<std::size_t>(rng() % n_);
  std::copy_n(row(first), dim_, r_.centroids.data());
  parallelFor(n_, [&](std::size_t i) { d2_[i] = sqdist(row(i), r_.centroids.data(), dim_); }, 256);
  const std::size_t trials = 2 + static_cast<std::size_t>(std::floor(std::log(double(k_))));
  std::vector<double> cum(n_), bpot(blocks_ * trials);
  std::vector<float> trial_rows(trials * dim_);
  std::vector<std::size_t> ids;
  rel_ = relBound(dim_);
  bm_.abs = absBound(dim_);
  bm_.eps = 2.0 * double(dim_ + 8) * 0x1.0p-24;  // ≥ twice γ_{d+3}, sqdist's relative rounding
  {
    const double e = bm_.eps + 1e-12;
    sg_ = std::sqrt((1.0 + e) / (1.0 - e));
    sh_ = std::sqrt(2.0 * bm_.abs / (1.0 - e));
  }
  slabel_.assign(n_, 0);
  sthr_.resize(n_);
  parallelFor(n_, [&](std::size_t i) { sthr_[i] = seedThreshold(d2_[i]); }, 256);
  centreSample();
  for (std::size_t c = 1; c < k_; ++c) {
    drawCandidates(rng, trials, cum, ids);
    candidatePotentials(c, ids, trial_rows, bpot);
    const std::size_t best = bestCandidate(ids.size(), bpot);
    std::copy_n(row(ids[best]), dim_, r_.centroids.data() + c * dim_);
    addSeed(c, trial_rows.data() + best * dim_, best);
  }
}

// the candidates of one seeding step, drawn with probability proportional to D²
void KMeansRun::drawCandidates(std::mt19937_64& rng, std::size_t trials, std::vector<double>& cum,
                               std::vector<std::size_t>& ids) {
  double acc = 0;
  for (std::size_t i = 0; i < n_; ++i) cum[i] = acc += d2_[i];
  const double total = acc;
  ids.clear();
  if (total > 0) {
    for (std::size_t t = 0; t < trials; ++t) {
      const double target = uniform01(rng) * total;
      std::size_t i = static_cast<std::size_t>(std::upper_bound(cum.begin(), cum.end(), target) - cum.begin());
      if (i >= n_) {  // rounding at the very end: the last point with mass
        i = n_ - 1;
        while (i > 0 && d2_[i] <= 0) --i;
      }
      ids.push_back(i);
    }
  } else {
    ids.push_back(static_cast<std::size_t>(rng() % n_));  // all points coincide with centroids
  }
}

// cdist of the step's T candidates (trial_rows) against seeds 0..c-1: the
// real distance from below. A candidate t leaves the D² of point i (of seed a)
// as it is when cdist ≥ sthr[i]: then ‖x - t‖ ≥ ‖t - a‖ - ‖x - a‖ = l with
// l ≥ u g + h, so l²(1 - e) > u²(1 + e) + 2 abs, and the float sqdist(x, t)
// exceeds sqdist(x, a) = d2 (BoundsMath: e and abs are sqdist's rounding).
void KMeansRun::reachOfCandidates(std::size_t c, std::size_t T, const std::vector<float>& trial_rows) {
  cdist_.resize(T * c);
  parallelFor(T * c, [&](std::size_t q) {
    const std::size_t t = q / c, a = q % c;
    cdist_[q] = bm_.lowerOf(double(sqdist(trial_rows.data() + t * dim_, r_.centroids.data() + a * dim_, dim_)));
  }, 256);
}

// bpot: the sums per block of the points' D² were candidate t added
void KMeansRun::candidatePotentials(std::size_t c, const std::vector<std::size_t>& ids, std::vector<float>& trial_rows,
                                    std::vector<double>& bpot) {
  const std::size_t T = ids.size();
  for (std::size_t t = 0; t < T; ++t) std::copy_n(row(ids[t]), dim_, trial_rows.data() + t * dim_);
  reachOfCandidates(c, T, trial_rows);
  const Reference ref = makeReference(trial_rows.data(), T, dim_, mean_.data());
  const bool direct = dim_ <= kDirectSeedDim || !ref.finite;
  const double rel = rel_, abs = bm_.abs;
  parallelBlocks(n_, kBlock, [&](std::size_t b0, std::size_t b1) {
    thread_local Scratch s;
    thread_local std::vector<char> need;
    double* pot = bpot.data() + blockOf(b0) * T;
    std::fill(pot, pot + T, 0.0);
    if (direct) {
      for (std::size_t i = b0; i < b1; ++i) {
        const double* cd = cdist_.data() + slabel_[i];
        const double thr = sthr_[i];
        const float d = d2_[i];
        for (std::size_t t = 0; t < T; ++t) {
          float v = d;
          if (cd[t * c] < thr) v = std::min(d, sqdist(row(i), trial_rows.data() + t * dim_, dim_));
          pot[t] += v;
        }
      }
      return;
    }
    for (std::size_t r0 = b0; r0 < b1; r0 += kRows) {
      const std::size_t rows = std::min(kRows, b1 - r0);
      need.resize(rows * T);
      std::size_t needed = 0;
      for (std::size_t ii = 0; ii < rows; ++ii) {
        const double* cd = cdist_.data() + slabel_[r0 + ii];
        const double thr = sthr_[r0 + ii];
        for (std::size_t t = 0; t < T; ++t) needed += need[ii * T + t] = cd[t * c] < thr;
      }
      // the products pay when many distances are left (the values are the same either way)
      const bool use_products = 4 * needed >= rows * T;
      if (use_products) products(row(r0), rows, ref, mean_.data(), dim_, s, centredAt(r0));
      for (std::size_t ii = 0; ii < rows; ++ii) {
        const std::size_t i = r0 + ii;
        const bool est = use_products && s.nxp[ii] < kHuge;
        for (std::size_t t = 0; t < T; ++t) {
          float v = d2_[i];
          if (need[ii * T + t]) {
            bool exact = true;
            if (est) {  // skipped when even the lower bound is beyond d2[i]
              const double nn = s.nxp[ii] + ref.norm[t];
              const double lower = nn - 2.0 * double(s.p[ii * T + t]) - (rel * nn + abs);
              exact = !(lower > double(d2_[i]));
            }
            if (exact) v = std::min(d2_[i], sqdist(row(i), trial_rows.data() + t * dim_, dim_));
          }
          pot[t] += v;
        }
      }
    }
  });
}

// seed c (candidate t of the step, at `centroid`): the points it is nearer take it,
// their D² its sqdist (the values its potential summed)
void KMeansRun::addSeed(std::size_t c, const float* centroid, std::size_t t) {
  const double* cd = cdist_.data() + t * c;
  parallelBlocks(n_, kBlock, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t i = b0; i < b1; ++i) {
      if (!(cd[slabel_[i]] < sthr_[i])) continue;
      const float f = sqdist(row(i), centroid, dim_);
      if (f < d2_[i]) {
        d2_[i] = f;
        slabel_[i] = static_cast<std::uint32_t>(c);
        sthr_[i] = seedThreshold(f);
      }
    }
  });
}

// the candidate of the smallest potential (reduced in block order; the first on ties)
std::size_t KMeansRun::bestCandidate(std::size_t T, const std::vector<double>& bpot) const {
  std::size_t best = 0;
  double best_pot = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < T; ++t) {
    double p = 0;
    for (std::size_t b = 0; b < blocks_; ++b) p += bpot[b * T + t];
    if (p < best_pot) {
      best_pot = p;
      best = t;
    }
  }
  return best;
}

// ---- Lloyd
// Each pass assigns every point to its nearest centroid (which also gives the
// statistics of the current centroids), then stops or moves the centroids:
// at most max_iterations moves, so the result's statistics always describe
// the centroids returned. It stops when no assignment changed, or when the
// last move shifted the centroids by at most shift_tol (squared, summed).
//
// The assignments are the exact scan's (nearestCentroid) at every pass, but
// most points skip it (Hamerly, "Making k-means even faster", 2010): u[i]
// bounds the distance to the point's centroid from above, l[i] the distance
// to every other one from below, both as real (not rounded) distances, and
// both moved by the centroid shifts after each move. When
// u²(1+ε) + a < l²(1-ε) - a, where ε and a bound the relative and absolute
// rounding of sqdist, the scan's float distances still rank the point's
// centroid strictly first: its label stands. Otherwise u is tightened with
// sqdist and, if still undecided, the point is assigned again (by the
// products, which also give a new l). So labels, sums and centroids are
// those of the plain algorithm, bit for bit, pass after pass.
//
// Sums are kept per block and cluster (in point order, as the plain
// reduction) and recomputed only where a label entered or left; a centroid
// whose cluster did not change is not recomputed (it would not move).
void KMeansRun::lloyd() {
  allocateLloyd();
  const std::uint32_t max_moves = std::max<std::uint32_t>(1, o_.max_iterations);
  for (std::uint32_t it = 0;; ++it) {
    const Reference ref = makeReference(r_.centroids.data(), k_, dim_, mean_.data());
    const TopMoves moves = topMoves();
    if (it > 0) halfSeparations();
    std::vector<char> bskipped(blocks_, 0);
    parallelBlocks(n_, kBlock,
                   [&](std::size_t b0, std::size_t b1) { assignBlock(it, ref, moves, b0, b1, bskipped); });
    bool skipped_any = false;
    for (std::size_t b = 0; b < blocks_; ++b) skipped_any = skipped_any || bskipped[b];
    if (skipped_any) d2_exact_ = false;
    const std::uint64_t changed = reduceTotals();
    r_.iterations = std::min(it + 1, max_moves);
    const bool converged = it > 0 && (changed == 0 || shift_ <= shift_tol_);
    if (converged || it == max_moves) break;
    moveCentroids();
  }
}

void KMeansRun::allocateLloyd() {
  bm_.eps = 2.0 * double(dim_ + 8) * 0x1.0p-24;  // ≥ twice γ_{d+3}, sqdist's relative rounding
  bsum_.assign(blocks_ * k_ * dim_, 0.0);
  binert_.assign(blocks_, 0.0);
  bcount_.assign(blocks_ * k_, 0);
  bdirty_.assign(blocks_ * k_, 1);
  bchanged_.assign(blocks_, 0);
  labels_.assign(n_, 0);
  label2_.assign(n_, 0);
  ub_.assign(n_, 0.0);
  lb_.assign(n_, 0.0);
  lb2_.assign(n_, 0.0);
  half_.assign(k_, 0.0);
  sum_.assign(k_ * dim_, 0.0);
  move_.assign(k_, 0.0);
  count_.assign(k_, 0);
  dirty_.assign(k_, 1);
}

// the three largest moves: what the lower bounds lose
TopMoves KMeansRun::topMoves() const {
  TopMoves t;
  t.k = k_;
  std::fill(t.top, t.top + 3, k_);
  for (std::size_t c = 0; c < k_; ++c) {
    double m = move_[c];
    std::size_t at = c;
    for (int q = 0; q < 3; ++q)
      if (t.top[q] == k_ || m > t.mtop[q]) {
        std::swap(m, t.mtop[q]);
        std::swap(at, t.top[q]);
        if (at == k_) break;
      }
  }
  return t;
}

// half the distance from each centroid to the nearest other one, from
// below: a point within it of its centroid (ρ-scaled) is decided too
// (Hamerly's s; ‖x - c_j‖ ≥ ‖c_a - c_j‖ - ‖x - c_a‖ ≥ 2 s_a - u)
void KMeansRun::halfSeparations() {
  parallelFor(k_, [&](std::size_t a) {
    double best = std::numeric_limits<double>::infinity();
    const float* ca = r_.centroids.data() + a * dim_;
    for (std::size_t c = 0; c < k_; ++c) {
      if (c == a) continue;
      const float* cc = r_.centroids.data() + c * dim_;
      double m = 0;
      for (std::size_t j = 0; j < dim_; ++j) {
        const double d = double(ca[j]) - double(cc[j]);
        m += d * d;
      }
      best = std::min(best, m);
    }
    half_[a] = 0.5 * std::sqrt(best) * BoundsMath::down;
  }, 4);
}

// One block of a pass: the labels of its points (kept by the bounds or
// assigned again), then its sums and counts of the clusters that changed.
void KMeansRun::assignBlock(std::uint32_t it, const Reference& ref, const TopMoves& moves, std::size_t b0,
                            std::size_t b1, std::vector<char>& bskipped) {
  const std::size_t b = blockOf(b0);
  thread_local QueueScratch t;
  BlockLabels bl{labels_.data(), bdirty_.data() + b * k_, it == 0};
  t.queue.clear();
  if (it == 0) {
    for (std::size_t i = b0; i < b1; ++i) t.queue.push_back(static_cast<std::uint32_t>(i));
  } else {
    screenBlock(moves, b0, b1, bl, t.queue, bskipped);
  }
  reassignQueued(ref, b0, b1, bl, t);
  bchanged_[b] = bl.changed;
  blockSums(b, b0, b1, bl.dirt);
}

// The block's points whose label the bounds (moved by the last shifts) or one
// or two exact distances decide; the others are queued for reassignment.
void KMeansRun::screenBlock(const TopMoves& moves, std::size_t b0, std::size_t b1, BlockLabels& bl,
                            std::vector<std::uint32_t>& queue, std::vector<char>& bskipped) {
  constexpr double up = BoundsMath::up, down = BoundsMath::down;
  const std::size_t b = blockOf(b0);
  for (std::size_t i = b0; i < b1; ++i) {
    const std::uint32_t a = labels_[i], a2 = label2_[i];
    double u = (ub_[i] + move_[a]) * up;
    const double l2 = std::max(0.0, lb2_[i] - move_[a2]) * down;    // to label2's centroid
    const double l = std::max(0.0, lb_[i] - moves.except(a, a2)) * down;  // to every other one
    lb_[i] = l;
    lb2_[i] = l2;
    if (bm_.decided(u, std::max(std::min(l, l2), (2.0 * half_[a] - u) * down))) {
      ub_[i] = u;
      bskipped[b] = 1;
      continue;
    }
    const float f = sqdist(row(i), r_.centroids.data() + a * dim_, dim_);
    d2_[i] = f;
    ub_[i] = u = bm_.upperOf(f);
    const double sep = (2.0 * half_[a] - u) * down;
    if (bm_.decided(u, std::max(std::min(l, l2), sep))) continue;
    if (a2 != a && bm_.decided(u, std::max(l, sep))) {
      // only label2's centroid can be as near: the scan picks one of the two
      const float f2 = sqdist(row(i), r_.centroids.data() + a2 * dim_, dim_);
      if (f2 < f || (f2 == f && a2 < a)) {
        bl.relabel(i, a2);
        label2_[i] = a;
        d2_[i] = f2;
        ub_[i] = bm_.upperOf(f2);
        lb2_[i] = bm_.lowerOf(double(f));
      } else {
        lb2_[i] = bm_.lowerOf(double(f2));
      }
      continue;
    }
    queue.push_back(static_cast<std::uint32_t>(i));
  }
}

// assign the undecided points again: the whole block when most are, else a gathered copy
void KMeansRun::reassignQueued(const Reference& ref, std::size_t b0, std::size_t b1, BlockLabels& bl,
                               QueueScratch& t) {
  const std::size_t q = t.queue.size();
  if (q == 0) return;
  const bool whole = 2 * q >= b1 - b0;
  const std::size_t rows_q = whole ? b1 - b0 : q;
  t.qlabel.resize(rows_q);
  t.qlabel2.resize(rows_q);
  t.qd.resize(rows_q);
  t.qsec.resize(rows_q);
  t.qrest.resize(rows_q);
  const Runner run{t.qlabel2.data(), t.qsec.data(), t.qrest.data()};
  if (whole) {
    assignRows(row(b0), b1 - b0, ref, mean_.data(), dim_, t.qlabel.data(), t.qd.data(), t.sc, &run, centredAt(b0));
    for (std::size_t j = 0; j < q; ++j) {  // keep the queued ones only: the others are decided
      const std::size_t ii = t.queue[j] - b0;
      t.qlabel[j] = t.qlabel[ii];
      t.qlabel2[j] = t.qlabel2[ii];
      t.qd[j] = t.qd[ii];
      t.qsec[j] = t.qsec[ii];
      t.qrest[j] = t.qrest[ii];
    }
  } else {
    t.qx.resize(q * dim_);
    for (std::size_t j = 0; j < q; ++j) std::copy_n(row(t.queue[j]), dim_, t.qx.data() + j * dim_);
    Centred pre;
    if (!xc_.empty()) {
      t.qxc.resize(q * dim_);
      t.qnx.resize(q);
      for (std::size_t j = 0; j < q; ++j) {
        std::copy_n(xc_.data() + std::size_t(t.queue[j]) * dim_, dim_, t.qxc.data() + j * dim_);
        t.qnx[j] = nx_[t.queue[j]];
      }
      pre = Centred{t.qxc.data(), t.qnx.data()};
    }
    assignRows(t.qx.data(), q, ref, mean_.data(), dim_, t.qlabel.data(), t.qd.data(), t.sc, &run, pre);
  }
  for (std::size_t j = 0; j < q; ++j) {
    const std::size_t i = t.queue[j];
    bl.relabel(i, t.qlabel[j]);
    label2_[i] = t.qlabel2[j];
    d2_[i] = t.qd[j];
    ub_[i] = bm_.upperOf(t.qd[j]);
    lb2_[i] = bm_.lowerOf(t.qsec[j]);
    lb_[i] = bm_.lowerOf(t.qrest[j]);
  }
}

// the block's sums and counts of the clusters a label entered or left
void KMeansRun::blockSums(std::size_t b, std::size_t b0, std::size_t b1, const char* dirt) {
  bool any = false;
  for (std::size_t c = 0; c < k_; ++c) any = any || dirt[c];
  if (!any) return;
  double* s = bsum_.data() + b * k_ * dim_;
  std::uint64_t* cnt = bcount_.data() + b * k_;
  for (std::size_t c = 0; c < k_; ++c)
    if (dirt[c]) {
      std::fill(s + c * dim_, s + (c + 1) * dim_, 0.0);
      cnt[c] = 0;
    }
  for (std::size_t i = b0; i < b1; ++i) {
    const std::uint32_t l = labels_[i];
    if (!dirt[l]) continue;
    ++cnt[l];
    const float* x = row(i);
    double* sl = s + l * dim_;
    for (std::size_t j = 0; j < dim_; ++j) sl[j] += x[j];
  }
}

// the totals of the clusters that changed, reduced in block order; the
// number of labels that changed
std::uint64_t KMeansRun::reduceTotals() {
  std::uint64_t changed = 0;
  for (std::size_t b = 0; b < blocks_; ++b) changed += bchanged_[b];
  for (std::size_t c = 0; c < k_; ++c) {
    bool d = false;
    for (std::size_t b = 0; b < blocks_; ++b) d = d || bdirty_[b * k_ + c];
    dirty_[c] = d;
    if (!d) continue;
    double* sc = sum_.data() + c * dim_;
    std::fill(sc, sc + dim_, 0.0);
    count_[c] = 0;
    for (std::size_t b = 0; b < blocks_; ++b) {
      const double* bs = bsum_.data() + (b * k_ + c) * dim_;
      for (std::size_t j = 0; j < dim_; ++j) sc[j] += bs[j];
      count_[c] += bcount_[b * k_ + c];
    }
  }
  std::fill(bdirty_.begin(), bdirty_.end(), 0);
  return changed;
}

// update; an empty cluster takes the point farthest from its centroid
void KMeansRun::moveCentroids() {
  shift_ = 0;
  std::vector<char> taken;
  if (std::find(count_.begin(), count_.end(), std::uint64_t(0)) != count_.end()) refreshD2();  // before any move
  for (std::size_t c = 0; c < k_; ++c) {
    if (count_[c] > 0 && !dirty_[c]) {  // same members, same mean: it does not move
      move_[c] = 0.0;
      continue;
    }
    float* cc = r_.centroids.data() + c * dim_;
    std::vector<float> old(cc, cc + dim_);
    if (count_[c] > 0) {
      for (std::size_t j = 0; j < dim_; ++j) cc[j] = static_cast<float>(sum_[c * dim_ + j] / double(count_[c]));
    } else {
      std::copy_n(row(farthestFree(taken)), dim_, cc);
    }
    double m = 0;
    for (std::size_t j = 0; j < dim_; ++j) {
      const double d = double(cc[j]) - double(old[j]);
      m += d * d;
    }
    shift_ += m;
    move_[c] = std::sqrt(m) * BoundsMath::up;
  }
  if (!taken.empty()) d2_exact_ = false;  // d2[far] = 0 below, not its distance
}

// the point farthest from its centroid not taken by another empty cluster yet; taken from now on
std::size_t KMeansRun::farthestFree(std::vector<char>& taken) {
  if (taken.empty()) taken.assign(n_, 0);
  std::size_t far = 0;
  float fd = -1.f;
  for (std::size_t i = 0; i < n_; ++i)
    if (!taken[i] && d2_[i] > fd) {
      fd = d2_[i];
      far = i;
    }
  taken[far] = 1;
  d2_[far] = 0.f;
  return far;
}

void KMeansRun::refreshD2() {
  if (d2_exact_) return;
  parallelBlocks(n_, kBlock, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t i = b0; i < b1; ++i) d2_[i] = sqdist(row(i), r_.centroids.data() + labels_[i] * dim_, dim_);
  });
  d2_exact_ = true;
}

// the statistics of the last pass: exact distances, reduced in block order
KMeansResult KMeansRun::finish() {
  refreshD2();
  parallelBlocks(n_, kBlock, [&](std::size_t b0, std::size_t b1) {
    double in = 0;
    for (std::size_t i = b0; i < b1; ++i) in += d2_[i];
    binert_[blockOf(b0)] = in;
  });
  double inertia = 0;
  for (std::size_t b = 0; b < blocks_; ++b) inertia += binert_[b];
  r_.inertia = inertia;
  r_.cluster_size = count_;
  return std::move(r_);
}

}  // namespace

KMeansResult kmeans(const float* all, std::size_t n_all, std::size_t dim, const KMeansOptions& o) {
  if (o.k == 0) throw Error("k-means: k must be positive");
  if (n_all < o.k)
    throw Error("k-means: " + std::to_string(n_all) + " descriptors cannot make " + std::to_string(o.k) +
                " clusters");
  std::mt19937_64 rng(o.seed);
  KMeansRun run(all, n_all, dim, o);
  run.seedPlusPlus(rng);
  run.lloyd();
  return run.finish();
}

}  // namespace semloc
