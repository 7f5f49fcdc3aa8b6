// fisher-eval: every frame of a descriptors artifact encoded by a registered
// encoder (default fisher) against a dictionary, straight through the
// library: PREFIX.f32 (frames x dim float32, row-major), PREFIX.labels.i32
// (int32 per frame, -1 unlabeled) and PREFIX.json ({frames, dim, encoder,
// params, seconds}). For measuring an encoder before the encode stage has it.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "semloc/error.hpp"
#include "semloc/parallel.hpp"
#include "semloc/plugins.hpp"
#include "semloc/schema.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  CLI::App app("Encode every frame of a descriptors artifact with a registered encoder (raw float32 output)");
  std::string descriptors, dictionary, prefix, encoder = "fisher";
  std::vector<std::string> params;
  app.add_option("--descriptors", descriptors, "descriptors artifact")->required();
  app.add_option("--dictionary", dictionary, "dictionary artifact (with /gmm for fisher)")->required();
  app.add_option("--out", prefix, "output prefix: PREFIX.f32, PREFIX.labels.i32, PREFIX.json")->required();
  app.add_option("--encoder", encoder, "registered encoder")->capture_default_str();
  app.add_option("--param", params, "encoder parameter KEY=VALUE, repeatable")->take_all();
  CLI11_PARSE(app, argc, argv);
  try {
    const auto t0 = std::chrono::steady_clock::now();
    const Dictionary dict = readDictionary(dictionary);
    DescriptorReader r(descriptors);
    const auto& h = r.header();
    if (h.dim != dict.dim) throw Error(descriptors + ": dimension " + std::to_string(h.dim) + ", the dictionary's is " +
                                       std::to_string(dict.dim));
    const auto& info = EncoderRegistry::instance().get(encoder);
    const Params p = resolveParams(info.params, params, "encoder " + encoder);
    auto probe = info.make(p);
    probe->prepare(dict);
    const std::size_t dim = probe->dim(), n = r.frames(), w = 2 * maxConcurrency();
    std::vector<std::vector<float>> x(w), row(w);
    std::ofstream out(prefix + ".f32", std::ios::binary);
    orderedPipeline(
        n, w, [&](std::size_t i, std::size_t s) { x[s].clear(); r.read(i, i + 1, x[s]); },
        [&](std::size_t, std::size_t s) {
          auto e = info.make(p);
          e->prepare(dict);
          row[s].assign(dim, 0.f);
          e->encode(x[s].data(), x[s].size() / h.dim, row[s].data());
        },
        [&](std::size_t, std::size_t s) {
          out.write(reinterpret_cast<const char*>(row[s].data()), std::streamsize(dim * sizeof(float)));
        });
    out.close();
    if (!out) throw Error(prefix + ".f32: write failed");
    std::ofstream lab(prefix + ".labels.i32", std::ios::binary);
    lab.write(reinterpret_cast<const char*>(h.frames.label.data()), std::streamsize(n * sizeof(std::int32_t)));
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Json meta = {{"frames", n}, {"dim", dim}, {"encoder", encoder}, {"params", p.json()}, {"seconds", secs},
                 {"descriptors", descriptors}, {"dictionary", dictionary}};
    std::ofstream(prefix + ".json") << meta.dump() << "\n";
    std::cout << meta.dump() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "fisher-eval: " << e.what() << "\n";
    return 1;
  }
}
