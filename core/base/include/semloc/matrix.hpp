#pragma once
// Dense float32 matrices and classifier outputs: the data the learning code,
// the classifiers and the histogram/prediction artifacts exchange.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace semloc {

/// Row-major dense matrix of float32.
struct Matrix {
  std::size_t rows = 0, cols = 0;
  std::vector<float> data;
  const float* row(std::size_t r) const { return data.data() + r * cols; }
  float* row(std::size_t r) { return data.data() + r * cols; }
};

struct PredictionSet {
  std::vector<std::int32_t> label;  // predicted class index per row
  Matrix scores;                    // rows x n_classes; meaning in score_kind
  std::string score_kind;           // e.g. "votes", "probability", "neighbour_fraction"
};

}  // namespace semloc
