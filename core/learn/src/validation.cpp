#include "semloc/validation.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "semloc/error.hpp"
#include "semloc/registry.hpp"

namespace semloc {
namespace {

void checkFoldCount(std::size_t n, int folds) {
  if (folds < 2) throw Error("folds: need at least 2 folds, got " + std::to_string(folds));
  if (static_cast<std::size_t>(folds) > n)
    throw Error("folds: " + std::to_string(folds) + " folds but only " + std::to_string(n) + " samples");
}

void checkLabels(const std::vector<std::int32_t>& y, int n_classes) {
  for (std::size_t i = 0; i < y.size(); ++i)
    if (y[i] < 0 || y[i] >= n_classes)
      throw Error("folds: sample " + std::to_string(i) + " has label " + std::to_string(y[i]) +
                  " outside [0, " + std::to_string(n_classes) + ")");
}

}  // namespace

std::vector<int> stratifiedFolds(const std::vector<std::int32_t>& y, int n_classes, int folds,
                                 std::uint64_t seed) {
  checkFoldCount(y.size(), folds);
  checkLabels(y, n_classes);
  std::vector<std::vector<std::size_t>> members(static_cast<std::size_t>(std::max(n_classes, 0)));
  for (std::size_t i = 0; i < y.size(); ++i) members[static_cast<std::size_t>(y[i])].push_back(i);
  std::mt19937_64 rng(seed);
  std::vector<int> fold(y.size(), -1);
  std::size_t next = 0;
  for (auto& m : members) {
    for (std::size_t i = m.size(); i > 1; --i) {
      const std::size_t j = static_cast<std::size_t>(rng() % i);
      std::swap(m[i - 1], m[j]);
    }
    for (std::size_t s : m) {
      fold[s] = static_cast<int>(next);
      next = (next + 1) % static_cast<std::size_t>(folds);
    }
  }
  return fold;
}

std::vector<int> blockFolds(std::size_t n, int folds) {
  checkFoldCount(n, folds);
  std::vector<int> fold(n);
  const auto f = static_cast<unsigned long long>(folds);
  for (std::size_t i = 0; i < n; ++i)
    fold[i] = static_cast<int>(static_cast<unsigned long long>(i) * f / static_cast<unsigned long long>(n));
  return fold;
}

void checkFoldSplit(const std::string& split, const std::string& what) {
  if (split != "blocks" && split != "random")
    throw Error(what + " '" + split + "' is not one of blocks, random");
}

std::vector<int> makeFolds(const std::vector<std::int32_t>& y, int n_classes, int folds, const std::string& split,
                           std::uint64_t seed) {
  checkFoldSplit(split, "folds: split");
  if (split == "random") return stratifiedFolds(y, n_classes, folds, seed);
  checkFoldCount(y.size(), folds);
  checkLabels(y, n_classes);
  return blockFolds(y.size(), folds);
}

std::vector<double> parseGrid(const std::string& text, const std::string& owner, const std::string& name) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && item[used] == ' ') ++used;
    if (used == 0 || used != item.size() || !std::isfinite(v) || v <= 0.0)
      throw Error(owner + ": " + name + ": '" + item + "' is not a positive number (" + name + "=" + text + ")");
    out.push_back(v);
  }
  if (out.empty()) throw Error(owner + ": " + name + " is empty");
  return out;
}

void balancedClassWeights(const std::vector<int>& count, std::size_t n, std::vector<int>& label,
                          std::vector<double>& weight) {
  int present = 0;
  for (int c : count) present += c > 0;
  for (std::size_t c = 0; c < count.size(); ++c)
    if (count[c] > 0) {
      label.push_back(static_cast<int>(c));
      weight.push_back(static_cast<double>(n) / (present * static_cast<double>(count[c])));
    }
}

Matrix selectRows(const Matrix& x, const std::vector<std::size_t>& rows) {
  Matrix out;
  out.rows = rows.size();
  out.cols = x.cols;
  out.data.resize(out.rows * out.cols);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r] >= x.rows) throw Error("selectRows: row " + std::to_string(rows[r]) + " out of range");
    std::copy(x.row(rows[r]), x.row(rows[r]) + x.cols, out.row(r));
  }
  return out;
}

FoldRows foldRows(const std::vector<int>& fold, int f) {
  FoldRows r;
  for (std::size_t i = 0; i < fold.size(); ++i) (fold[i] == f ? r.test : r.train).push_back(i);
  return r;
}

void fitOnRows(Classifier& c, const Matrix& x, const std::vector<std::int32_t>& y, int n_classes,
               const std::vector<std::size_t>& rows) {
  std::vector<std::int32_t> yr;
  yr.reserve(rows.size());
  for (auto i : rows) yr.push_back(y[i]);
  c.fit(selectRows(x, rows), yr, n_classes);
}

ValidationResult crossValidate(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes,
                               const std::string& classifier, const Params& params, int folds,
                               const std::string& split, std::uint64_t seed) {
  if (x.rows != y.size())
    throw Error("validate: " + std::to_string(x.rows) + " rows but " + std::to_string(y.size()) + " labels");
  const auto& info = ClassifierRegistry::instance().get(classifier);
  const auto fold = makeFolds(y, n_classes, folds, split, seed);

  ValidationResult r;
  r.classifier = classifier;
  r.params = params.json();
  r.folds = folds;
  r.split = split;
  r.seed = seed;
  std::vector<std::int32_t> pooled(y.size(), -1);
  for (int f = 0; f < folds; ++f) {
    const auto [train, test] = foldRows(fold, f);
    std::vector<std::int32_t> ytest;
    std::vector<char> seen(static_cast<std::size_t>(n_classes), 0);
    for (auto i : train) seen[static_cast<std::size_t>(y[i])] = 1;
    for (auto i : test) ytest.push_back(y[i]);
    // With "blocks" the training part may lack classes: the classifier still
    // gets the full n_classes (scores keep one column per class).
    auto c = info.make(params);
    try {
      fitOnRows(*c, x, y, n_classes, train);
    } catch (const Error& e) {
      const auto present = std::count(seen.begin(), seen.end(), char{1});
      throw Error("fold " + std::to_string(f) + " (" + split + ", training part holds " + std::to_string(present) +
                  " of " + std::to_string(n_classes) + " classes): " + e.what());
    }
    auto pred = c->predict(selectRows(x, test));
    for (std::size_t k = 0; k < test.size(); ++k) pooled[test[k]] = pred.label[k];
    Metrics m = computeMetrics(ytest, pred.label, static_cast<std::size_t>(n_classes));
    FoldResult fr;
    fr.train = train.size();
    fr.test = test.size();
    fr.accuracy = m.accuracy;
    fr.balanced_accuracy = m.balanced_accuracy.value_or(0.0);
    fr.fit_info = c->fitInfo();
    r.fold.push_back(std::move(fr));
  }
  double sa = 0.0, sb = 0.0;
  for (const auto& f : r.fold) {
    sa += f.accuracy;
    sb += f.balanced_accuracy;
  }
  r.mean_accuracy = sa / folds;
  r.mean_balanced_accuracy = sb / folds;
  double ss = 0.0;
  for (const auto& f : r.fold) ss += (f.accuracy - r.mean_accuracy) * (f.accuracy - r.mean_accuracy);
  r.std_accuracy = folds > 1 ? std::sqrt(ss / (folds - 1)) : 0.0;
  r.pooled = computeMetrics(y, pooled, static_cast<std::size_t>(n_classes));
  return r;
}

Json ValidationResult::toJson(const ClassList& classes) const {
  Json j;
  j["classifier"] = classifier;
  j["params"] = params;
  j["folds"] = folds;
  j["split"] = split;
  j["seed"] = seed;
  j["n_frames"] = pooled.n_frames;
  j["classes"] = classes.code;
  Json pf = Json::array();
  for (std::size_t f = 0; f < fold.size(); ++f)
    pf.push_back({{"fold", f},
                  {"train", fold[f].train},
                  {"test", fold[f].test},
                  {"accuracy", fold[f].accuracy},
                  {"balanced_accuracy", fold[f].balanced_accuracy},
                  {"fit_info", fold[f].fit_info}});
  j["per_fold"] = pf;
  j["mean_accuracy"] = mean_accuracy;
  j["std_accuracy"] = std_accuracy;
  j["mean_balanced_accuracy"] = mean_balanced_accuracy;
  Json conf = Json::array();
  for (std::size_t t = 0; t < pooled.n_classes; ++t) {
    Json row = Json::array();
    for (std::size_t p = 0; p < pooled.n_classes; ++p) row.push_back(pooled.count(t, p));
    conf.push_back(row);
  }
  j["pooled"] = {{"accuracy", pooled.accuracy},
                 {"balanced_accuracy", pooled.balanced_accuracy.value_or(0.0)},
                 {"confusion", conf}};
  return j;
}

}  // namespace semloc
