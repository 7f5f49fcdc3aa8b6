// bench-learn: our k-means (semloc::kmeans) and word assignment
// (semloc::assignNearest) on real descriptors, the assignment against faiss's
// exact flat index (faiss::IndexFlatL2) on the same rows and centroids.
// A benchmark: it prints measured numbers, it asserts nothing about timings.
#include <CLI/CLI.hpp>
#include <faiss/IndexFlat.h>
#include <omp.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "semloc/kmeans.hpp"
#include "semloc/parallel.hpp"
#include "semloc/schema.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using FaissIdx = std::int64_t;  // faiss::idx_t (faiss::Index::idx_t before 1.7.4)
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

bool endsWith(const std::string& s, const std::string& t) {
  return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
}

struct Data {
  std::vector<float> values;
  std::size_t rows = 0, dim = 0;
  std::string what;
};

// .npy version 1/2/3, little-endian float32, C order, 2-D
Data readNpy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  char magic[8];
  in.read(magic, 8);
  if (!in || std::memcmp(magic, "\x93NUMPY", 6) != 0) throw std::runtime_error(path + ": not a .npy file");
  std::uint32_t hlen = 0;
  if (magic[6] == 1) {
    unsigned char b[2];
    in.read(reinterpret_cast<char*>(b), 2);
    hlen = b[0] | (b[1] << 8);
  } else {
    unsigned char b[4];
    in.read(reinterpret_cast<char*>(b), 4);
    hlen = b[0] | (b[1] << 8) | (b[2] << 16) | (std::uint32_t(b[3]) << 24);
  }
  std::string h(hlen, '\0');
  in.read(h.data(), hlen);
  if (h.find("'<f4'") == std::string::npos) throw std::runtime_error(path + ": dtype is not '<f4' (float32)");
  if (h.find("'fortran_order': False") == std::string::npos) throw std::runtime_error(path + ": not C order");
  const auto p = h.find("'shape': (");
  if (p == std::string::npos) throw std::runtime_error(path + ": no shape");
  unsigned long long n = 0, d = 0;
  if (std::sscanf(h.c_str() + p + 10, "%llu, %llu", &n, &d) != 2) throw std::runtime_error(path + ": shape is not 2-D");
  Data r;
  r.rows = n;
  r.dim = d;
  r.values.resize(n * d);
  in.read(reinterpret_cast<char*>(r.values.data()), std::streamsize(n * d * sizeof(float)));
  if (!in) throw std::runtime_error(path + ": truncated");
  r.what = path + " (.npy)";
  return r;
}

void writeNpy(const std::string& path, const float* v, std::size_t n, std::size_t d) {
  std::string h = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(n) + ", " +
                  std::to_string(d) + "), }";
  const std::size_t total = 10 + h.size() + 1;
  h.append((64 - total % 64) % 64, ' ');
  h.push_back('\n');
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path);
  out.write("\x93NUMPY\x01\x00", 8);
  const unsigned char len[2] = {static_cast<unsigned char>(h.size() & 0xff), static_cast<unsigned char>(h.size() >> 8)};
  out.write(reinterpret_cast<const char*>(len), 2);
  out.write(h.data(), std::streamsize(h.size()));
  out.write(reinterpret_cast<const char*>(v), std::streamsize(n * d * sizeof(float)));
  if (!out) throw std::runtime_error("cannot write " + path);
}

Data readInput(const std::string& path, std::size_t dim) {
  if (endsWith(path, ".h5")) {
    semloc::DescriptorReader r(path);
    const auto& h = r.header();
    Data d;
    d.rows = h.total();
    d.dim = h.dim;
    r.readRows(0, d.rows, d.values);
    d.what = path + " (descriptors: detector " + h.detector + ", feature " + h.feature + ")";
    return d;
  }
  if (endsWith(path, ".npy")) return readNpy(path);
  if (dim == 0) throw std::runtime_error(path + ": raw float32 input needs --dim");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw std::runtime_error("cannot open " + path);
  const auto bytes = static_cast<std::size_t>(in.tellg());
  if (bytes % (4 * dim) != 0) throw std::runtime_error(path + ": size is not a multiple of 4 x dim bytes");
  Data d;
  d.dim = dim;
  d.rows = bytes / (4 * dim);
  d.values.resize(d.rows * dim);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(d.values.data()), std::streamsize(bytes));
  d.what = path + " (raw float32)";
  return d;
}

// best wall time of `repeat` calls after one warm-up call
double bestOf(int repeat, const std::function<void()>& f) {
  f();
  double best = 1e300;
  for (int i = 0; i < std::max(1, repeat); ++i) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, seconds(t0, Clock::now()));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "bench-learn: semloc's k-means and word assignment on real descriptors, the assignment against\n"
      "faiss::IndexFlatL2 (exact, brute force) on the same rows and centroids. Prints measured numbers only.\n\n"
      "Input (positional): a descriptors artifact written by `describe` (*.h5), a float32 C-order 2-D\n"
      "NumPy array (*.npy), or raw little-endian float32 rows (any other name; give --dim).\n"
      "The training sample is drawn as the cluster stage draws it (SelectionSampler with --seed, at most\n"
      "--max-samples rows, in file order); k-means runs --runs times on it with seeds seed, seed+1, ...\n"
      "Assignment: the sample against the centroids of the first run, by assignNearest (TBB,\n"
      "tbb::global_control) and by faiss (OpenMP, omp_set_num_threads), at each of --assign-threads;\n"
      "labels are compared with the exact scan (nearestCentroid, row by row).\n"
      "--dump-sample FILE.npy writes the sample (float32, shape n x dim) for kmeans_sklearn.py."};
  std::string input, dump;
  std::size_t dim = 0;
  semloc::KMeansOptions o;
  unsigned runs = 1, threads = 0;
  int assign_repeat = 5;
  std::vector<unsigned> assign_threads = {1, 2};
  bool check_threads = true, skip_assign = false;
  app.add_option("input", input, "descriptors: *.h5 (describe), *.npy (float32 2-D), else raw float32")->required();
  app.add_option("--dim", dim, "row length of raw float32 input");
  app.add_option("-k,--k", o.k, "dictionary size K")->capture_default_str();
  app.add_option("--seed", o.seed, "seed of the sample and of the first k-means run")->capture_default_str();
  app.add_option("--runs", runs, "k-means runs (seeds seed .. seed+runs-1) on the same sample")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--max-iterations", o.max_iterations, "Lloyd iterations at most")->capture_default_str();
  app.add_option("--tolerance", o.tolerance, "k-means tolerance (as the cluster stage)")->capture_default_str();
  app.add_option("--max-samples", o.max_samples, "sample size at most, as the cluster stage (0 = all)")
      ->capture_default_str();
  app.add_option("--threads", threads, "threads of the k-means runs (0 = all cores)")->capture_default_str();
  app.add_flag("!--no-thread-check", check_threads,
               "skip re-running the first seed with 1 thread to check the result is identical");
  app.add_option("--assign-threads", assign_threads, "thread counts of the assignment comparison")
      ->capture_default_str();
  app.add_option("--assign-repeat", assign_repeat, "timed repetitions of each assignment (best is kept)")
      ->capture_default_str();
  app.add_flag("--no-assign", skip_assign, "k-means only");
  app.add_option("--dump-sample", dump, "write the clustered sample to this .npy file");
  CLI11_PARSE(app, argc, argv);

  try {
    Data d = readInput(input, dim);
    if (d.rows == 0 || d.dim == 0) throw std::runtime_error(input + ": no rows");
    // the sample, as buildDictionary draws it
    const std::uint64_t want = (o.max_samples > 0 && d.rows > o.max_samples) ? o.max_samples : d.rows;
    std::vector<float> sample;
    const float* x = d.values.data();
    if (want < d.rows) {
      semloc::SelectionSampler sampler(d.rows, want, o.seed);
      sample.reserve(want * d.dim);
      for (std::size_t i = 0; i < d.rows; ++i)
        if (sampler.take()) sample.insert(sample.end(), x + i * d.dim, x + (i + 1) * d.dim);
      x = sample.data();
    }
    const std::size_t n = want, D = d.dim, K = o.k;
    std::printf("bench-learn: %s: %zu rows x %zu; sample %zu rows (max_samples %" PRIu64 ", seed %" PRIu64 ")\n",
                d.what.c_str(), d.rows, D, n, o.max_samples, o.seed);
    if (!dump.empty()) {
      writeNpy(dump, x, n, D);
      std::printf("bench-learn: sample written to %s (float32, shape %zu x %zu)\n", dump.c_str(), n, D);
    }

    // ---- k-means
    const std::size_t cores = semloc::maxConcurrency();
    const std::size_t kt = threads == 0 ? cores : threads;
    semloc::KMeansOptions ko = o;
    ko.max_samples = 0;  // sampled already, as the cluster stage does
    std::printf("\nk-means: K %zu, max_iterations %u, tolerance %g, %zu thread(s)\n\n", K, o.max_iterations,
                o.tolerance, kt);
    std::printf("| seed | iterations | inertia | wall s |\n|---:|---:|---:|---:|\n");
    semloc::KMeansResult first;
    double sum_in = 0, sum_it = 0, sum_t = 0, min_t = 1e300;
    {
      tbb::global_control g(tbb::global_control::max_allowed_parallelism, kt);
      for (unsigned r = 0; r < runs; ++r) {
        ko.seed = o.seed + r;
        const auto t0 = Clock::now();
        auto res = semloc::kmeans(x, n, D, ko);
        const double t = seconds(t0, Clock::now());
        std::printf("| %" PRIu64 " | %u | %.9g | %.3f |\n", ko.seed, res.iterations, res.inertia, t);
        std::fflush(stdout);
        sum_in += res.inertia;
        sum_it += res.iterations;
        sum_t += t;
        min_t = std::min(min_t, t);
        if (r == 0) first = std::move(res);
      }
    }
    std::printf("\nkmeans: runs %u, mean inertia %.9g, mean iterations %.2f, mean wall %.3f s, min wall %.3f s\n",
                runs, sum_in / runs, sum_it / runs, sum_t / runs, min_t);
    if (check_threads && kt != 1) {
      tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
      ko.seed = o.seed;
      auto one = semloc::kmeans(x, n, D, ko);
      const bool same = one.centroids == first.centroids && one.iterations == first.iterations &&
                        one.inertia == first.inertia && one.cluster_size == first.cluster_size;
      std::printf("determinism: seed %" PRIu64 " with 1 thread vs %zu threads: %s\n", o.seed, kt,
                  same ? "identical" : "DIFFERENT");
    }
    if (skip_assign) return 0;

    // ---- assignment: the sample against the first run's centroids
    const float* c = first.centroids.data();
    std::vector<std::uint32_t> exact(n);
    semloc::parallelFor(n, [&](std::size_t i) { exact[i] = semloc::nearestCentroid(x + i * D, c, K, D); }, 256);
    std::vector<std::uint32_t> ours(n);
    std::vector<FaissIdx> fl(n);
    std::vector<float> fd(n);
    faiss::IndexFlatL2 index(static_cast<FaissIdx>(D));
    index.add(static_cast<FaissIdx>(K), c);
    const double work = double(n) * double(K);
    std::printf("\nassignment: %zu rows x %zu words, dim %zu (best of %d after a warm-up)\n\n", n, K, D, assign_repeat);
    std::printf("| method | threads | wall s | descriptors x words / s | labels != exact scan |\n"
                "|---|---:|---:|---:|---:|\n");
    for (unsigned t : assign_threads) {
      if (t == 0) continue;
      double tours, tfaiss;
      {
        tbb::global_control g(tbb::global_control::max_allowed_parallelism, t);
        tours = bestOf(assign_repeat, [&] { semloc::assignNearest(x, n, c, K, D, ours.data()); });
      }
      omp_set_num_threads(int(t));
      tfaiss = bestOf(assign_repeat, [&] { index.search(static_cast<FaissIdx>(n), x, 1, fd.data(), fl.data()); });
      std::size_t bad_ours = 0, bad_faiss = 0;
      for (std::size_t i = 0; i < n; ++i) {
        bad_ours += ours[i] != exact[i];
        bad_faiss += fl[i] != FaissIdx(exact[i]);
      }
      std::printf("| ours (assignNearest) | %u | %.4f | %.4g | %zu |\n", t, tours, work / tours, bad_ours);
      std::printf("| faiss IndexFlatL2 | %u | %.4f | %.4g | %zu |\n", t, tfaiss, work / tfaiss, bad_faiss);
      std::fflush(stdout);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench-learn: %s\n", e.what());
    return 1;
  }
}
