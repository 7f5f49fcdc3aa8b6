#include "semloc/esf.hpp"

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <random>

#include "semloc/error.hpp"

namespace semloc {

namespace {

constexpr int kGrid = 64;
constexpr int kGridH = kGrid / 2;
constexpr int kBins = 64;

// pcl_round
inline float pclRound(float v) { return v < 0.f ? std::ceil(v - 0.5f) : std::floor(v + 0.5f); }

// voxel coordinate of a point coordinate (PCL's asymmetric rounding kept)
inline int cell(float v) {
  return v < 0.0f ? static_cast<int>(std::floor(v) + kGridH) : static_cast<int>(std::ceil(v) + kGridH - 1);
}

class Grid {
 public:
  Grid() : v_(static_cast<std::size_t>(kGrid) * kGrid * kGrid, 0) {}
  std::uint8_t& at(int x, int y, int z) {
    return v_[(static_cast<std::size_t>(x) * kGrid + static_cast<std::size_t>(y)) * kGrid + static_cast<std::size_t>(z)];
  }
  // voxelize9: every point marks its voxel and the 26 around it
  void mark(const std::vector<Eigen::Vector3f>& pts) {
    for (const auto& p : pts) {
      const int xx = cell(p.x()), yy = cell(p.y()), zz = cell(p.z());
      for (int x = -1; x < 2; ++x)
        for (int y = -1; y < 2; ++y)
          for (int z = -1; z < 2; ++z) {
            const int xi = xx + x, yi = yy + y, zi = zz + z;
            if (xi < 0 || yi < 0 || zi < 0 || xi >= kGrid || yi >= kGrid || zi >= kGrid) continue;
            at(xi, yi, zi) = 1;
          }
    }
  }
  // PCL's lci: 3D Bresenham from (x1,y1,z1) towards (x2,y2,z2) counting
  // occupied voxels; 0 = in, 1 = out, 2 = mixed (ratio = in / all)
  int lci(int x1, int y1, int z1, int x2, int y2, int z2, float& ratio, int& incnt, int& pointcount) {
    int voxelcount = 0, voxel_in = 0;
    int act[3] = {x1, y1, z1};
    const int dx = x2 - x1, dy = y2 - y1, dz = z2 - z1;
    const int x_inc = dx < 0 ? -1 : 1, y_inc = dy < 0 ? -1 : 1, z_inc = dz < 0 ? -1 : 1;
    const int l = std::abs(dx), m = std::abs(dy), n = std::abs(dz);
    const int dx2 = 2 * l, dy2 = 2 * m, dz2 = 2 * n;
    auto visit = [&] {
      ++voxelcount;
      voxel_in += static_cast<int>(at(act[0], act[1], act[2]) == 1);
    };
    if (l >= m && l >= n) {
      int err_1 = dy2 - l, err_2 = dz2 - l;
      for (int i = 1; i < l; ++i) {
        visit();
        if (err_1 > 0) { act[1] += y_inc; err_1 -= dx2; }
        if (err_2 > 0) { act[2] += z_inc; err_2 -= dx2; }
        err_1 += dy2;
        err_2 += dz2;
        act[0] += x_inc;
      }
    } else if (m >= l && m >= n) {
      int err_1 = dx2 - m, err_2 = dz2 - m;
      for (int i = 1; i < m; ++i) {
        visit();
        if (err_1 > 0) { act[0] += x_inc; err_1 -= dy2; }
        if (err_2 > 0) { act[2] += z_inc; err_2 -= dy2; }
        err_1 += dx2;
        err_2 += dz2;
        act[1] += y_inc;
      }
    } else {
      int err_1 = dy2 - n, err_2 = dx2 - n;
      for (int i = 1; i < n; ++i) {
        visit();
        if (err_1 > 0) { act[1] += y_inc; err_1 -= dz2; }
        if (err_2 > 0) { act[0] += x_inc; err_2 -= dz2; }
        err_1 += dy2;
        err_2 += dx2;
        act[2] += z_inc;
      }
    }
    visit();
    incnt = voxel_in;
    pointcount = voxelcount;
    if (voxel_in >= voxelcount - 1) return 0;
    if (voxel_in <= 7) return 1;
    ratio = static_cast<float>(voxel_in) / static_cast<float>(voxelcount);
    return 2;
  }

 private:
  std::vector<std::uint8_t> v_;
};

}  // namespace

std::vector<float> computeEsf(const Cloud& cloud, const EsfOptions& opt) {
  if (opt.samples == 0) throw Error("esf: samples must be > 0");
  // finite points, centred on their centroid and scaled into a sphere of radius 32 voxels
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(cloud.size());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : cloud)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      pts.emplace_back(p.x, p.y, p.z);
      sum += pts.back().cast<double>();
    }
  if (pts.size() < 3) return {};
  const Eigen::Vector3f centroid = (sum / static_cast<double>(pts.size())).cast<float>();
  float max_distance = 0.f;
  for (auto& p : pts) {
    p -= centroid;
    max_distance = std::max(max_distance, p.norm());
  }
  if (!(max_distance > 0.f)) return {};
  const float scale = 1.0f / max_distance * static_cast<float>(kGridH);
  for (auto& p : pts) p *= scale;

  Grid grid;
  grid.mark(pts);

  const std::size_t sample_size = opt.samples;
  const std::uint64_t max_draws = static_cast<std::uint64_t>(opt.max_tries) * sample_size;
  std::mt19937_64 rng(opt.seed);
  const std::uint64_t maxindex = pts.size();

  std::vector<float> d2v, d3v, wt_d3;
  std::vector<int> wt_d2;
  d2v.reserve(sample_size * 3);
  d3v.reserve(sample_size);
  wt_d2.reserve(sample_size * 3);
  wt_d3.reserve(sample_size);
  std::array<float, kBins> h_in{}, h_out{}, h_mix{}, h_mix_ratio{}, h_a3_in{}, h_a3_out{}, h_a3_mix{}, h_d3_in{},
      h_d3_out{}, h_d3_mix{};

  const float pih = static_cast<float>(M_PI) / 2.0f;
  float ratio = 0.f;
  std::uint64_t draws = 0;
  std::size_t accepted = 0;
  while (accepted < sample_size) {
    if (++draws > max_draws) return {};
    const auto index1 = static_cast<std::size_t>(rng() % maxindex);
    const auto index2 = static_cast<std::size_t>(rng() % maxindex);
    const auto index3 = static_cast<std::size_t>(rng() % maxindex);
    if (index1 == index2 || index1 == index3 || index2 == index3) continue;
    const Eigen::Vector3f &p1 = pts[index1], &p2 = pts[index2], &p3 = pts[index3];

    // A3
    Eigen::Vector3f v21 = p2 - p1, v31 = p3 - p1, v23 = p2 - p3;
    const float a = v21.norm(), b = v31.norm(), c = v23.norm(), s = (a + b + c) * 0.5f;
    if (s * (s - a) * (s - b) * (s - c) <= 0.001f) continue;
    v21.normalize();
    v31.normalize();
    v23.normalize();
    const int th1 = static_cast<int>(pclRound(std::acos(std::abs(v21.dot(v31))) / pih * (kBins - 1)));
    const int th2 = static_cast<int>(pclRound(std::acos(std::abs(v23.dot(v31))) / pih * (kBins - 1)));
    const int th3 = static_cast<int>(pclRound(std::acos(std::abs(v23.dot(v21))) / pih * (kBins - 1)));
    if (th1 < 0 || th1 >= kBins || th2 < 0 || th2 >= kBins || th3 < 0 || th3 >= kBins) continue;
    ++accepted;

    // D2
    d2v.push_back((p1 - p2).norm());
    d2v.push_back((p1 - p3).norm());
    d2v.push_back((p2 - p3).norm());

    // IN, OUT, MIXED, ratio line tracing along the three sides
    int vxlcnt_sum = 0, p_cnt = 0, vxlcnt = 0;
    int pcnt[3] = {0, 0, 0};
    const Eigen::Vector3f* ends[3][2] = {{&p1, &p2}, {&p1, &p3}, {&p2, &p3}};
    for (int e = 0; e < 3; ++e) {
      const auto& ps = *ends[e][0];
      const auto& pt = *ends[e][1];
      wt_d2.push_back(grid.lci(cell(ps.x()), cell(ps.y()), cell(ps.z()), cell(pt.x()), cell(pt.y()), cell(pt.z()),
                               ratio, vxlcnt, pcnt[e]));
      if (wt_d2.back() == 2) h_mix_ratio[static_cast<std::size_t>(pclRound(ratio * (kBins - 1)))]++;
      vxlcnt_sum += vxlcnt;
      p_cnt += pcnt[e];
    }
    const int pcnt1 = pcnt[0], pcnt2 = pcnt[1], pcnt3 = pcnt[2];

    // D3 (Heron's formula)
    d3v.push_back(std::sqrt(std::sqrt(s * (s - a) * (s - b) * (s - c))));
    if (vxlcnt_sum <= 21) {
      wt_d3.push_back(0);
      h_a3_out[th1] += static_cast<float>(pcnt3) / 32.0f;
      h_a3_out[th2] += static_cast<float>(pcnt1) / 32.0f;
      h_a3_out[th3] += static_cast<float>(pcnt2) / 32.0f;
    } else if (p_cnt - vxlcnt_sum < 4) {
      h_a3_in[th1] += static_cast<float>(pcnt3) / 32.0f;
      h_a3_in[th2] += static_cast<float>(pcnt1) / 32.0f;
      h_a3_in[th3] += static_cast<float>(pcnt2) / 32.0f;
      wt_d3.push_back(1);
    } else {
      h_a3_mix[th1] += static_cast<float>(pcnt3) / 32.0f;
      h_a3_mix[th2] += static_cast<float>(pcnt1) / 32.0f;
      h_a3_mix[th3] += static_cast<float>(pcnt2) / 32.0f;
      wt_d3.push_back(static_cast<float>(vxlcnt_sum) / static_cast<float>(p_cnt));
    }
  }

  float maxd2 = 0, maxd3 = 0;
  for (float v : d2v) maxd2 = std::max(maxd2, v);
  for (float v : d3v) maxd3 = std::max(maxd3, v);

  for (std::size_t i = 0; i < sample_size; ++i) {
    const int index = static_cast<int>(pclRound(d3v[i] / maxd3 * (kBins - 1)));
    if (index < 0 || index >= kBins) continue;
    if (wt_d3[i] >= 0.999f)
      h_d3_in[static_cast<std::size_t>(index)]++;
    else if (wt_d3[i] <= 0.001f)
      h_d3_out[static_cast<std::size_t>(index)]++;
    else
      h_d3_mix[static_cast<std::size_t>(index)]++;
  }
  for (std::size_t i = 0; i < d2v.size(); ++i) {
    const auto index = static_cast<std::size_t>(pclRound(d2v[i] / maxd2 * (kBins - 1)));
    if (wt_d2[i] == 0) h_in[index]++;
    if (wt_d2[i] == 1) h_out[index]++;
    if (wt_d2[i] == 2) h_mix[index]++;
  }

  const float weights[10] = {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 1.0f, 1.0f, 2.0f, 2.0f, 2.0f};
  std::vector<float> hist;
  hist.reserve(kEsfDim);
  auto put = [&](const std::array<float, kBins>& h, float w) {
    for (float v : h) hist.push_back(v * w);
  };
  put(h_a3_in, weights[0]);
  put(h_a3_out, weights[1]);
  put(h_a3_mix, weights[2]);
  put(h_d3_in, weights[3]);
  put(h_d3_out, weights[4]);
  put(h_d3_mix, weights[5]);
  put(h_in, 0.5f * weights[6]);
  put(h_out, weights[7]);
  put(h_mix, weights[8]);
  put(h_mix_ratio, 0.5f * weights[9]);
  float sm = 0;
  for (float v : hist) sm += v;
  if (!(sm > 0)) return {};
  for (float& v : hist) v /= sm;
  return hist;
}

}  // namespace semloc
