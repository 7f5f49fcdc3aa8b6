// knn: k nearest training rows by chi2 (sum (x-y)^2/(x+y), 0/0 terms = 0) or
// squared l2 distance, majority vote.
//
// Neighbours are the k smallest (distance, training row) pairs, so equal
// distances go to the earlier training row; k is capped at the training size.
// Vote ties: among the classes with the most votes, the one whose nearest
// member among the k neighbours comes first in that order wins (i.e. the tied
// class with the closest neighbour). scores: "neighbour_fraction", votes / k.
// Saved in /model: train float32[N, dim], labels int32[N]; attributes k, dim,
// n_classes, distance.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/kernels.hpp"
#include "semloc/plugins.hpp"
#include "semloc/registry.hpp"
#include "semloc/parallel.hpp"

namespace semloc {
namespace {

class Knn final : public Classifier {
 public:
  explicit Knn(const Params& p) {
    const auto k = p.integer("k");
    if (k < 1) throw Error("classifier knn: k must be >= 1, got " + std::to_string(k));
    k_ = static_cast<std::size_t>(k);
    distance_name_ = p.str("distance");
    distance_ = parseDistance(distance_name_, "classifier knn");
  }

  void fit(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes) override {
    if (x.rows == 0) throw Error("classifier knn: no training rows");
    if (x.rows != y.size())
      throw Error("classifier knn: " + std::to_string(x.rows) + " rows but " + std::to_string(y.size()) + " labels");
    for (std::size_t i = 0; i < y.size(); ++i)
      if (y[i] < 0 || y[i] >= n_classes)
        throw Error("classifier knn: row " + std::to_string(i) + " has label " + std::to_string(y[i]) +
                    " outside [0, " + std::to_string(n_classes) + ")");
    checkValues(x);
    train_ = x;
    labels_ = y;
    n_classes_ = n_classes;
  }

  PredictionSet predict(const Matrix& x) const override {
    if (train_.rows == 0) throw Error("classifier knn: predict before fit/load");
    if (x.cols != train_.cols)
      throw Error("classifier knn: rows of dimension " + std::to_string(x.cols) + ", the model has dimension " +
                  std::to_string(train_.cols));
    checkValues(x);
    const std::size_t n = train_.rows, k = std::min(k_, n), C = static_cast<std::size_t>(n_classes_);
    PredictionSet out;
    out.label.assign(x.rows, -1);
    out.scores.rows = x.rows;
    out.scores.cols = C;
    out.scores.data.assign(x.rows * C, 0.0f);
    out.score_kind = "neighbour_fraction";
    parallelFor(x.rows, [&](std::size_t r) {
      std::vector<double> d(n);
      for (std::size_t j = 0; j < n; ++j) d[j] = distance(distance_, x.row(r), train_.row(j), x.cols);
      std::vector<std::size_t> idx(n);
      std::iota(idx.begin(), idx.end(), std::size_t{0});
      auto closer = [&](std::size_t a, std::size_t b) { return d[a] != d[b] ? d[a] < d[b] : a < b; };
      std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(k), idx.end(), closer);
      std::vector<std::size_t> votes(C, 0), first(C, k);
      for (std::size_t q = 0; q < k; ++q) {
        const auto c = static_cast<std::size_t>(labels_[idx[q]]);
        ++votes[c];
        first[c] = std::min(first[c], q);
      }
      std::size_t best = 0;
      for (std::size_t c = 1; c < C; ++c)
        if (votes[c] > votes[best] || (votes[c] == votes[best] && first[c] < first[best])) best = c;
      out.label[r] = static_cast<std::int32_t>(best);
      float* s = out.scores.row(r);
      for (std::size_t c = 0; c < C; ++c) s[c] = static_cast<float>(static_cast<double>(votes[c]) / static_cast<double>(k));
    });
    return out;
  }

  void save(H5Group& g) const override {
    if (train_.rows == 0) throw Error("classifier knn: save before fit");
    g.write("train", train_.data, {train_.rows, train_.cols});
    g.write("labels", labels_);
    g.attr("k", static_cast<std::int64_t>(k_));
    g.attr("distance", distance_name_);
    g.attr("dim", static_cast<std::int64_t>(train_.cols));
    g.attr("n_classes", static_cast<std::int64_t>(n_classes_));
  }

  void load(const H5Group& g) override {
    if (static_cast<std::size_t>(g.attrInt("k")) != k_) g.fail("k", "differs from the classifier parameter k");
    if (g.attrString("distance") != distance_name_)
      g.fail("distance", "differs from the classifier parameter distance");
    n_classes_ = static_cast<int>(g.attrInt("n_classes"));
    std::vector<hsize_t> dims;
    g.read("train", train_.data, &dims);
    if (dims.size() != 2 || dims[0] == 0) g.fail("train", "shape is not [N > 0, dim]");
    train_.rows = dims[0];
    train_.cols = dims[1];
    if (static_cast<std::int64_t>(train_.cols) != g.attrInt("dim")) g.fail("train", "column count differs from dim");
    g.read("labels", labels_);
    if (labels_.size() != train_.rows) g.fail("labels", "length differs from the rows of train");
    for (auto l : labels_)
      if (l < 0 || l >= n_classes_) g.fail("labels", "label outside [0, n_classes)");
  }

  Json fitInfo() const override {
    return {{"k", k_}, {"k_effective", std::min(k_, train_.rows)}, {"distance", distance_name_},
            {"n_train", train_.rows}};
  }

 private:
  void checkValues(const Matrix& x) const {
    for (std::size_t i = 0; i < x.data.size(); ++i) {
      const float v = x.data[i];
      if (!std::isfinite(v) || (distance_ == Distance::Chi2 && v < 0.0f))
        throw Error("classifier knn: row " + std::to_string(i / std::max<std::size_t>(x.cols, 1)) +
                    (distance_ == Distance::Chi2 ? " has a negative or non-finite value (chi2 needs values >= 0)"
                                                 : " has a non-finite value"));
    }
  }

  std::size_t k_ = 7;
  std::string distance_name_;
  Distance distance_ = Distance::Chi2;
  Matrix train_;
  std::vector<std::int32_t> labels_;
  int n_classes_ = 0;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Classifier,
                {"knn",
                 "k nearest neighbours, majority vote; vote ties go to the tied class with the nearest "
                 "neighbour; equal distances to the earlier training row",
                 {{"k", 7, "number of neighbours (capped at the training size)"},
                  {"distance", "chi2", "chi2 (sum (x-y)^2/(x+y)) | l2 (Euclidean)"}},
                 [](const semloc::Params& p) -> std::unique_ptr<semloc::Classifier> {
                   return std::make_unique<semloc::Knn>(p);
                 }});
