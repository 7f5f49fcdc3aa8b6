#include "semloc/metrics.hpp"

#include <string>

#include "semloc/error.hpp"

namespace semloc {

namespace {
std::optional<double> meanDefined(const std::vector<ClassMetrics>& pc,
                                  std::optional<double> ClassMetrics::*field) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& c : pc) {
    if ((c.*field).has_value()) {
      sum += *(c.*field);
      ++n;
    }
  }
  if (n == 0) return std::nullopt;
  return sum / static_cast<double>(n);
}
}  // namespace

Metrics computeMetrics(const std::vector<std::int32_t>& truth,
                       const std::vector<std::int32_t>& predicted, std::size_t n_classes) {
  if (truth.size() != predicted.size())
    throw Error("metrics: " + std::to_string(truth.size()) + " truth labels but " +
                std::to_string(predicted.size()) + " predictions");
  if (truth.empty()) throw Error("metrics: no frames to score");
  if (n_classes == 0) throw Error("metrics: no classes");

  Metrics m;
  m.n_classes = n_classes;
  m.n_frames = truth.size();
  m.confusion.assign(n_classes * n_classes, 0);
  const auto C = static_cast<std::int64_t>(n_classes);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] < 0 || truth[i] >= C)
      throw Error("metrics: frame " + std::to_string(i) + ": truth label " +
                  std::to_string(truth[i]) + " is not a class index in [0, " +
                  std::to_string(C) + ")");
    if (predicted[i] < 0 || predicted[i] >= C)
      throw Error("metrics: frame " + std::to_string(i) + ": predicted label " +
                  std::to_string(predicted[i]) + " is not a class index in [0, " +
                  std::to_string(C) + ")");
    ++m.confusion[static_cast<std::size_t>(truth[i]) * n_classes +
                  static_cast<std::size_t>(predicted[i])];
  }

  m.per_class.resize(n_classes);
  for (std::size_t r = 0; r < n_classes; ++r) {
    for (std::size_t c = 0; c < n_classes; ++c) {
      const std::int64_t v = m.count(r, c);
      m.per_class[r].support += v;
      m.per_class[c].predicted += v;
    }
    m.per_class[r].true_positive = m.count(r, r);
    m.correct += m.count(r, r);
  }
  for (auto& c : m.per_class) {
    const double tp = static_cast<double>(c.true_positive);
    if (c.support > 0) c.recall = tp / static_cast<double>(c.support);
    if (c.predicted > 0) c.precision = tp / static_cast<double>(c.predicted);
    if (c.support + c.predicted > 0) c.f1 = 2.0 * tp / static_cast<double>(c.support + c.predicted);
  }
  m.accuracy = static_cast<double>(m.correct) / static_cast<double>(m.n_frames);
  m.balanced_accuracy = meanDefined(m.per_class, &ClassMetrics::recall);
  m.macro_precision = meanDefined(m.per_class, &ClassMetrics::precision);
  m.macro_f1 = meanDefined(m.per_class, &ClassMetrics::f1);

  m.confusion_normalized.assign(n_classes * n_classes, std::nullopt);
  for (std::size_t r = 0; r < n_classes; ++r) {
    const std::int64_t s = m.per_class[r].support;
    if (s == 0) continue;
    for (std::size_t c = 0; c < n_classes; ++c)
      m.confusion_normalized[r * n_classes + c] =
          static_cast<double>(m.count(r, c)) / static_cast<double>(s);
  }
  return m;
}

std::optional<Metrics> labelledMetrics(const std::vector<std::int32_t>& truth,
                                       const std::vector<std::int32_t>& predicted, std::size_t n_classes) {
  if (truth.size() != predicted.size())
    throw Error("metrics: " + std::to_string(truth.size()) + " truth labels but " +
                std::to_string(predicted.size()) + " predictions");
  std::vector<std::int32_t> t, p;
  for (std::size_t i = 0; i < truth.size(); ++i)
    if (truth[i] >= 0) {
      t.push_back(truth[i]);
      p.push_back(predicted[i]);
    }
  if (t.empty()) return std::nullopt;
  return computeMetrics(t, p, n_classes);
}

}  // namespace semloc
