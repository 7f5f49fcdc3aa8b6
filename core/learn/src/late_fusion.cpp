#include "semloc/late_fusion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "semloc/error.hpp"

namespace semloc {

namespace {

constexpr double kLogFloor = 1e-12;

struct Score {
  double accuracy = 0.0, log_likelihood = 0.0;
};

/// The fused out-of-fold training scores' accuracy and mean log-likelihood.
Score oofScore(const std::vector<ModelInfo>& m, const std::vector<double>& relative) {
  double sum = 0.0;
  for (double v : relative) sum += v;
  std::vector<double> w(relative.size());
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = relative[i] / sum;
  const int C = static_cast<int>(m[0].classes.size());
  const std::size_t n = m[0].train_labels.size();
  std::size_t correct = 0;
  double ll = 0.0;
  std::vector<const float*> rows(m.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < m.size(); ++k) rows[k] = m[k].calibration->cv.scores.row(i);
    const auto f = geometricMean(rows, w, C);
    const auto best = static_cast<std::int32_t>(std::max_element(f.begin(), f.end()) - f.begin());
    const auto truth = m[0].train_labels[i];
    correct += best == truth;
    ll += std::log(std::max(static_cast<double>(f[static_cast<std::size_t>(truth)]), kLogFloor));
  }
  return {static_cast<double>(correct) / static_cast<double>(n), ll / static_cast<double>(n)};
}

bool preferWeight(double w, double than) {
  const double a = std::abs(std::log(w)), b = std::abs(std::log(than));
  if (a != b) return a < b;
  return w < than;
}

std::vector<double> normalized(const std::vector<double>& r) {
  double sum = 0.0;
  for (double v : r) sum += v;
  std::vector<double> w(r.size());
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = r[i] / sum;
  return w;
}

}  // namespace

std::vector<float> geometricMean(const std::vector<const float*>& probs, const std::vector<double>& w, int C) {
  std::vector<double> z(static_cast<std::size_t>(C), 0.0);
  std::vector<bool> supported(static_cast<std::size_t>(C), false);
  for (int c = 0; c < C; ++c) {
    for (std::size_t m = 0; m < probs.size(); ++m) {
      if (w[m] <= 0.0) continue;
      const double p = probs[m][c];
      supported[static_cast<std::size_t>(c)] = supported[static_cast<std::size_t>(c)] || p > 0.0;
      z[static_cast<std::size_t>(c)] += w[m] * std::log(std::max(p, kLogFloor));
    }
  }
  double zmax = -std::numeric_limits<double>::infinity();
  for (int c = 0; c < C; ++c)
    if (supported[static_cast<std::size_t>(c)]) zmax = std::max(zmax, z[static_cast<std::size_t>(c)]);
  std::vector<float> out(static_cast<std::size_t>(C), 0.0f);
  if (!std::isfinite(zmax)) {  // no class supported: uniform
    for (auto& v : out) v = 1.0f / static_cast<float>(C);
    return out;
  }
  std::vector<double> e(static_cast<std::size_t>(C), 0.0);
  double sum = 0.0;
  for (int c = 0; c < C; ++c) {
    const auto i = static_cast<std::size_t>(c);
    e[i] = supported[i] ? std::exp(z[i] - zmax) : 0.0;
    sum += e[i];
  }
  for (int c = 0; c < C; ++c) out[static_cast<std::size_t>(c)] = static_cast<float>(e[static_cast<std::size_t>(c)] / sum);
  return out;
}

Json LateFusion::toJson() const {
  return {{"weights", weights},
          {"relative_weights", relative},
          {"oof_accuracy", oof_accuracy},
          {"oof_log_likelihood", oof_log_likelihood},
          {"table", table}};
}

LateFusion lateFusion(const std::vector<PredictionArtifact>& p, const std::vector<std::string>& p_paths,
                      const std::vector<ModelInfo>& m, const std::vector<std::string>& m_paths,
                      const std::vector<std::string>& m_hashes, const std::vector<double>& grid) {
  const std::size_t M = p.size();
  if (p_paths.size() != M || m.size() != M || m_paths.size() != M || m_hashes.size() != M)
    throw Error("fuse: " + std::to_string(M) + " predictions but " + std::to_string(m.size()) +
                " models: give one --model per --predictions, in the same order");
  if (M < 2) throw Error("fuse: late fusion needs at least 2 predictions (and their models), got " + std::to_string(M));
  if (grid.empty()) throw Error("fuse: the weight grid is empty");
  for (double g : grid)
    if (!(g > 0.0) || !std::isfinite(g)) throw Error("fuse: a grid weight is not a positive number");
  for (std::size_t k = 0; k < M; ++k) {
    const auto& mi = m[k];
    const auto& pk = p[k];
    if (!mi.calibration || mi.calibration->folds == 0)
      fail(m_paths[k], "has no out-of-fold calibrated training predictions to choose the fusion weights on "
                       "(train it with --calibration-folds >= 2, the default)");
    if (pk.predictions.score_kind != kCalibratedKind)
      fail(p_paths[k], "scores are '" + pk.predictions.score_kind +
                           "', not calibrated probabilities (classify with a model that calibrates, not smoothed)");
    bool named = false;
    for (const auto& in : pk.prov.inputs)
      named = named || (in.contains("xxh3_64") && in["xxh3_64"] == m_hashes[k]);
    if (!named)
      fail(p_paths[k], "was not made with the model " + m_paths[k] +
                           " (its provenance names no input with that file's content hash): give each --predictions "
                           "with its own --model, in the same order");
    if (pk.classes.code != mi.classes.code)
      fail(p_paths[k], "class list differs from its model's (" + m_paths[k] + ")");
    if (k == 0) continue;
    if (pk.frames.id != p[0].frames.id)
      fail(p_paths[k], "does not list the same frames in the same order as " + p_paths[0]);
    if (mi.classes.code != m[0].classes.code) fail(m_paths[k], "class list differs from " + m_paths[0] + "'s");
    if (mi.train_ids != m[0].train_ids || mi.train_labels != m[0].train_labels)
      fail(m_paths[k], "was trained on other frames (ids or labels) than " + m_paths[0] +
                           ": the weights are chosen on one training walk");
  }

  LateFusion out;
  std::vector<double> w(M, 1.0);
  Score chosen{};
  for (std::size_t k = 1; k < M; ++k) {
    double best_w = 1.0;
    Score best{-1.0, 0.0};
    for (double g : grid) {
      auto cand = w;
      cand[k] = g;
      const Score s = oofScore(m, cand);
      out.table.push_back({{"model", k}, {"weights", cand}, {"oof_accuracy", s.accuracy},
                           {"oof_log_likelihood", s.log_likelihood}});
      const bool better = s.accuracy > best.accuracy ||
                          (s.accuracy == best.accuracy && (s.log_likelihood > best.log_likelihood ||
                                                           (s.log_likelihood == best.log_likelihood &&
                                                            preferWeight(g, best_w))));
      if (better) {
        best = s;
        best_w = g;
      }
    }
    w[k] = best_w;
    chosen = best;
  }
  out.relative = w;
  out.weights = normalized(w);
  out.oof_accuracy = chosen.accuracy;
  out.oof_log_likelihood = chosen.log_likelihood;

  auto& f = out.fused;
  static_cast<SequenceHeader&>(f) = static_cast<const SequenceHeader&>(p[0]);
  f.prov = Provenance{};
  f.classifier = "fuse";
  const int C = static_cast<int>(p[0].classes.size());
  const std::size_t n = p[0].frames.size();
  f.predictions.score_kind = kCalibratedKind;
  f.predictions.scores.rows = n;
  f.predictions.scores.cols = static_cast<std::size_t>(C);
  f.predictions.scores.data.resize(n * static_cast<std::size_t>(C));
  f.predictions.label.resize(n);
  std::vector<const float*> rows(M);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < M; ++k) rows[k] = p[k].predictions.scores.row(i);
    const auto s = geometricMean(rows, out.weights, C);
    std::copy(s.begin(), s.end(), f.predictions.scores.row(i));
    f.predictions.label[i] = static_cast<std::int32_t>(std::max_element(s.begin(), s.end()) - s.begin());
  }
  return out;
}

}  // namespace semloc
