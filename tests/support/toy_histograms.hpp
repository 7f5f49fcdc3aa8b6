#pragma once
// Synthetic labelled histograms for the classifier tests (svm, knn, model,
// validation): class c puts its mass around bins 2c..2c+1 plus uniform noise;
// `overlap` in [0, 1] blends every class towards the same flat profile.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "semloc/plugins.hpp"
#include "semloc/schema.hpp"

namespace semloc::test {

struct Toy {
  Matrix x;
  std::vector<std::int32_t> y;
};

inline Toy toyData(int n_classes, int per_class, std::size_t dim, double overlap, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Toy t;
  t.x.cols = dim;
  for (int i = 0; i < per_class; ++i)
    for (int c = 0; c < n_classes; ++c) {
      std::vector<double> h(dim);
      double sum = 0.0;
      for (std::size_t d = 0; d < dim; ++d) {
        const bool own = d / 2 == static_cast<std::size_t>(c) % (dim / 2);
        const double peak = own ? 4.0 * (1.0 - overlap) : 0.0;
        h[d] = peak * u(rng) + (own ? 0.5 : 0.0) + (0.3 + 3.0 * overlap) * u(rng);
        if (!own && u(rng) < 0.15) h[d] = 0.0;  // exact zeros: exercise 0/0 terms
        sum += h[d];
      }
      for (auto v : h) t.x.data.push_back(static_cast<float>(sum > 0 ? v / sum : 0.0));
      t.y.push_back(c);
      ++t.x.rows;
    }
  return t;
}

/// The rows of class c first (in their order), then the others: a "walk"
/// whose first room is c alone, for block folds that lack a class.
inline Toy classFirst(const Toy& toy, std::int32_t c) {
  Toy t;
  t.x.cols = toy.x.cols;
  for (bool first : {true, false})
    for (std::size_t i = 0; i < toy.x.rows; ++i)
      if ((toy.y[i] == c) == first) {
        t.x.data.insert(t.x.data.end(), toy.x.row(i), toy.x.row(i) + t.x.cols);
        t.y.push_back(toy.y[i]);
        ++t.x.rows;
      }
  return t;
}

inline HistogramSet toHistogramSet(const Toy& t, int n_classes, const std::string& sequence) {
  HistogramSet h;
  h.prov.stage = "test";
  h.sequence = sequence;
  static const char* codes[] = {"CR", "HA", "PO", "SO", "TR", "TO", "SE", "VC", "WH", "EA"};
  for (int c = 0; c < n_classes; ++c) {
    h.classes.code.push_back(codes[c]);
    h.classes.name.push_back(std::string("class ") + codes[c]);
  }
  for (std::size_t i = 0; i < t.x.rows; ++i) {
    h.frames.id.push_back(sequence + "-" + std::to_string(i));
    h.frames.cloud.push_back("/nowhere/" + std::to_string(i) + ".pcd");
    h.frames.label.push_back(t.y[i]);
    h.descriptors.push_back(10);
  }
  h.encoding = "bow";
  h.detector = "uniform";
  h.feature = "shot";
  h.histograms = t.x;
  return h;
}

}  // namespace semloc::test
