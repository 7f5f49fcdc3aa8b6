// bench-compare: semloc's descriptors against pcl-baseline's, frame by frame.
//
//   bench-compare KEYPOINTS.h5 DESCRIPTORS.h5 BASELINE.bin [MIN_NEIGHBOURS]
//
// Keypoints are matched by position (both are cloud points chosen by
// pcl::UniformSampling). Prints one line of key=value: frames, keypoints,
// described (by semloc), max_abs_diff over every bin of the described ones,
// differing (values not bit-identical), drop_mismatch (keypoints semloc
// dropped that the baseline's neighbour count (< MIN_NEIGHBOURS, default 5)
// or non-finite values do not explain, or the reverse), unmatched (keypoints
// found on one side only). Exit 0 when everything matched within 1e-5, 3
// otherwise, 1 on unreadable input.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <tuple>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/schema.hpp"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::cerr << "usage: bench-compare KEYPOINTS.h5 DESCRIPTORS.h5 BASELINE.bin [MIN_NEIGHBOURS]\n";
    return 2;
  }
  const int min_nn = argc > 4 ? std::atoi(argv[4]) : 5;
  try {
    semloc::KeypointReader kr(argv[1]);
    semloc::DescriptorReader dr(argv[2]);
    std::ifstream bin(argv[3], std::ios::binary);
    if (!bin) throw semloc::Error(std::string(argv[3]) + ": cannot open");
    const auto dim = dr.header().dim;
    std::uint64_t keypoints = 0, described = 0, differing = 0, drop_mismatch = 0, unmatched = 0;
    double worst = 0;
    for (std::size_t f = 0; f < kr.frames(); ++f) {
      std::uint64_t n = 0;
      std::int32_t bdim = 0;
      bin.read(reinterpret_cast<char*>(&n), sizeof n);
      bin.read(reinterpret_cast<char*>(&bdim), sizeof bdim);
      if (!bin || bdim != static_cast<std::int32_t>(dim))
        throw semloc::Error(std::string(argv[3]) + ": frame " + std::to_string(f) + " missing or of another dim");
      using Key = std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>;
      auto key = [](const float* p) {
        std::uint32_t a, b, c;
        std::memcpy(&a, p, 4), std::memcpy(&b, p + 1, 4), std::memcpy(&c, p + 2, 4);
        return Key{a, b, c};
      };
      std::map<Key, std::size_t> where;
      std::vector<std::int32_t> count(n);
      std::vector<float> values(n * dim);
      for (std::uint64_t i = 0; i < n; ++i) {
        float xyz[3];
        bin.read(reinterpret_cast<char*>(xyz), sizeof xyz);
        bin.read(reinterpret_cast<char*>(&count[i]), 4);
        bin.read(reinterpret_cast<char*>(&values[i * dim]), 4 * dim);
        where[key(xyz)] = i;
      }
      if (!bin) throw semloc::Error(std::string(argv[3]) + ": truncated in frame " + std::to_string(f));
      std::vector<float> xyz, resp, dv;
      std::vector<std::int64_t> idx, kp;
      kr.frame(f, xyz, idx, resp);
      dr.read(f, f + 1, dv, &kp);
      keypoints += idx.size();
      if (idx.size() != n) unmatched += idx.size() > n ? idx.size() - n : n - idx.size();
      std::vector<char> kept(idx.size(), 0);
      for (std::size_t r = 0; r < kp.size(); ++r) {
        const auto k = static_cast<std::size_t>(kp[r]);
        kept[k] = 1;
        auto it = where.find(key(&xyz[3 * k]));
        if (it == where.end()) {
          ++unmatched;
          continue;
        }
        ++described;
        const float* b = &values[it->second * dim];
        const float* a = &dv[r * dim];
        for (std::uint32_t d = 0; d < dim; ++d) {
          worst = std::max(worst, std::fabs(double(a[d]) - double(b[d])));
          if (a[d] != b[d] && std::getenv("BENCH_COMPARE_VERBOSE"))
            std::fprintf(stderr, "frame %zu keypoint %zu (%g %g %g) bin %u: semloc %.9g baseline %.9g (count %d)\n", f,
                         k, xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2], d, a[d], b[d], count[it->second]);
          differing += a[d] != b[d];
        }
      }
      for (std::size_t k = 0; k < idx.size(); ++k) {
        auto it = where.find(key(&xyz[3 * k]));
        if (it == where.end()) {
          if (!kept[k]) ++unmatched;
          continue;
        }
        bool finite = true;
        for (std::uint32_t d = 0; d < dim; ++d) finite = finite && std::isfinite(values[it->second * dim + d]);
        const bool baseline_keeps = count[it->second] >= std::max(min_nn, 1) && finite;
        drop_mismatch += baseline_keeps != bool(kept[k]);
      }
    }
    std::printf("frames=%zu keypoints=%llu described=%llu max_abs_diff=%.3g differing=%llu drop_mismatch=%llu "
                "unmatched=%llu\n",
                kr.frames(), (unsigned long long)keypoints, (unsigned long long)described, worst,
                (unsigned long long)differing, (unsigned long long)drop_mismatch, (unsigned long long)unmatched);
    return worst <= 1e-5 && drop_mismatch == 0 && unmatched == 0 ? 0 : 3;
  } catch (const std::exception& e) {
    std::cerr << "bench-compare: " << e.what() << "\n";
    return 1;
  }
}
