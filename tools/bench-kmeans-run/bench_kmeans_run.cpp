// bench-kmeans-run: one k-means run on a float32 .npy sample, by semloc's
// kmeans() or by faiss::Clustering (when built with faiss), for
// tools/bench-kmeans. Writes the centroids (.npy, K x D float32) and prints
// one line `bench-kmeans-run: method M wall_s W iterations I threads T ...`.
// The wall time is that of the clustering call alone (the sample is read
// before the clock starts). It asserts nothing: a measurement.
#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "semloc/kmeans.hpp"

#ifdef SEMLOC_WITH_FAISS
#include <faiss/Clustering.h>
#include <faiss/IndexFlat.h>
#include <omp.h>
#endif

namespace {

using Clock = std::chrono::steady_clock;

struct Sample {
  std::vector<float> values;
  std::size_t rows = 0, dim = 0;
};

// .npy version 1/2/3, little-endian float32, C order, 2-D
Sample readNpy(const std::string& path) {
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
  if (!in) throw std::runtime_error(path + ": truncated header");
  if (h.find("'<f4'") == std::string::npos) throw std::runtime_error(path + ": dtype is not '<f4' (float32)");
  if (h.find("'fortran_order': False") == std::string::npos) throw std::runtime_error(path + ": not C order");
  const auto p = h.find("'shape': (");
  unsigned long long n = 0, d = 0;
  if (p == std::string::npos || std::sscanf(h.c_str() + p + 10, "%llu, %llu", &n, &d) != 2 || d == 0)
    throw std::runtime_error(path + ": shape is not 2-D");
  Sample s;
  s.rows = n;
  s.dim = d;
  s.values.resize(n * d);
  in.read(reinterpret_cast<char*>(s.values.data()), std::streamsize(n * d * sizeof(float)));
  if (!in) throw std::runtime_error(path + ": truncated data");
  return s;
}

void writeNpy(const std::string& path, const float* v, std::size_t n, std::size_t d) {
  std::string h = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(n) + ", " +
                  std::to_string(d) + "), }";
  const std::size_t total = 10 + h.size() + 1;
  h.append((64 - total % 64) % 64, ' ');
  h.push_back('\n');
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out.write("\x93NUMPY\x01\x00", 8);
    const unsigned char len[2] = {static_cast<unsigned char>(h.size() & 0xff),
                                  static_cast<unsigned char>(h.size() >> 8)};
    out.write(reinterpret_cast<const char*>(len), 2);
    out.write(h.data(), std::streamsize(h.size()));
    out.write(reinterpret_cast<const char*>(v), std::streamsize(n * d * sizeof(float)));
    out.close();
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot rename " + tmp + " to " + path);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "bench-kmeans-run: one k-means run on a float32 C-order 2-D .npy sample, for tools/bench-kmeans.\n"
      "--method semloc: semloc::kmeans (greedy k-means++, Lloyd; every row of the sample: max_samples 0).\n"
      "--method faiss: faiss::Clustering with an IndexFlatL2 (faiss's own k-means: random init, niter\n"
      "iterations, no tolerance), max_points_per_centroid set so that it uses the whole sample."};
  std::string method = "semloc", sample_path, out;
  semloc::KMeansOptions o;
  o.max_samples = 0;
  int threads = 0, niter = 25;
  app.add_option("--method", method, "semloc or faiss")->check(CLI::IsMember({"semloc", "faiss"}));
  app.add_option("--sample", sample_path, "float32 .npy sample (n x D)")->required();
  app.add_option("-k,--k", o.k, "clusters")->required()->check(CLI::PositiveNumber);
  app.add_option("--seed", o.seed, "seed (semloc: seeding; faiss: ClusteringParameters::seed)")->capture_default_str();
  app.add_option("--max-iterations", o.max_iterations, "semloc: Lloyd iterations at most")->capture_default_str();
  app.add_option("--tolerance", o.tolerance, "semloc: the cluster stage's --tolerance")->capture_default_str();
  app.add_option("--niter", niter, "faiss: ClusteringParameters::niter (faiss's default 25)")->capture_default_str();
  app.add_option("--threads", threads, "threads (0 = all cores): TBB for semloc, OpenMP for faiss")
      ->capture_default_str();
  app.add_option("--centroids", out, "write the centroids here (.npy, K x D float32)")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    const Sample s = readNpy(sample_path);
    if (s.rows < o.k)
      throw std::runtime_error(sample_path + ": " + std::to_string(s.rows) + " rows cannot make " +
                               std::to_string(o.k) + " clusters");
    std::vector<float> centroids;
    std::string extra;
    double wall = 0;
    unsigned iterations = 0;
    if (method == "semloc") {
      std::unique_ptr<tbb::global_control> limit;
      if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
      const auto t0 = Clock::now();
      semloc::KMeansResult r = semloc::kmeans(s.values.data(), s.rows, s.dim, o);
      wall = std::chrono::duration<double>(Clock::now() - t0).count();
      iterations = r.iterations;
      centroids = std::move(r.centroids);
      char b[160];
      std::snprintf(b, sizeof b, " max_iterations %u tolerance %g own_inertia %.9g", o.max_iterations, o.tolerance,
                    r.inertia);
      extra = b;
    } else {
#ifdef SEMLOC_WITH_FAISS
      if (threads > 0) omp_set_num_threads(threads);
      faiss::ClusteringParameters cp;  // faiss's defaults, but for the three below
      cp.niter = niter;
      cp.seed = static_cast<int>(o.seed);
      cp.max_points_per_centroid = static_cast<int>((s.rows + o.k - 1) / o.k) + 1;  // no subsampling
      cp.verbose = false;
      faiss::Clustering clus(int(s.dim), int(o.k), cp);
      faiss::IndexFlatL2 index(int(s.dim));
      const auto t0 = Clock::now();
      clus.train(std::int64_t(s.rows), s.values.data(), index);
      wall = std::chrono::duration<double>(Clock::now() - t0).count();
      iterations = static_cast<unsigned>(clus.iteration_stats.size());
      centroids = clus.centroids;
      char b[200];
      std::snprintf(b, sizeof b, " niter %d nredo %d max_points_per_centroid %d spherical %d own_objective %.9g",
                    cp.niter, cp.nredo, cp.max_points_per_centroid, int(cp.spherical),
                    clus.iteration_stats.empty() ? 0.0 : double(clus.iteration_stats.back().obj));
      extra = b;
#else
      std::fprintf(stderr, "bench-kmeans-run: built without faiss (libfaiss-dev not found at configure time)\n");
      return 3;
#endif
    }
    writeNpy(out, centroids.data(), o.k, s.dim);
    std::printf("bench-kmeans-run: method %s wall_s %.3f iterations %u threads %d rows %zu dim %zu k %u seed %llu%s\n",
                method.c_str(), wall, iterations, threads, s.rows, s.dim, unsigned(o.k),
                static_cast<unsigned long long>(o.seed), extra.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench-kmeans-run: %s\n", e.what());
    return 1;
  }
}
