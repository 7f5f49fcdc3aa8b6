#include "semloc/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "semloc/error.hpp"
#include "semloc/plugins.hpp"
#include "semloc/validation.hpp"

namespace semloc {

namespace {

constexpr double kLogFloor = 1e-12;

bool isProbabilityKind(const std::string& kind) { return kind == "probability" || kind == kCalibratedKind; }

/// Smoothed scores are no classifier's: calibrating them is a mix-up. Any
/// other kind (a plug-in's own, e.g. docs/plugins.md's negative_sq_distance)
/// is a score where higher means more likely.
void checkKind(const std::string& kind) {
  if (kind.empty() || kind == "hmm_filtered" || kind == "window_votes")
    throw Error("calibration: '" + kind + "' is not a classifier's score kind");
}

/// softmax(z / T) into out over present classes; returns log p of class `of`
/// (or 0 when of < 0).
double softmaxInto(const double* z, int C, double temperature, const std::uint8_t* present, double* out, int of) {
  double zmax = -std::numeric_limits<double>::infinity();
  int n_present = 0;
  for (int c = 0; c < C; ++c)
    if (!present || present[c]) {
      zmax = std::max(zmax, z[c] / temperature);
      ++n_present;
    }
  if (n_present == 0) {
    for (int c = 0; c < C; ++c) out[c] = 1.0 / C;
    return of >= 0 ? std::log(1.0 / C) : 0.0;
  }
  double sum = 0.0;
  for (int c = 0; c < C; ++c) {
    out[c] = (!present || present[c]) ? std::exp(z[c] / temperature - zmax) : 0.0;
    sum += out[c];
  }
  for (int c = 0; c < C; ++c) out[c] /= sum;
  return of >= 0 ? z[of] / temperature - zmax - std::log(sum) : 0.0;
}

}  // namespace

double scoreLogit(float raw, const std::string& kind) {
  checkKind(kind);
  const double v = raw;
  if (!std::isfinite(v)) throw Error("calibration: a raw score (" + kind + ") is not finite");
  if (isProbabilityKind(kind)) return std::log(std::max(v, kLogFloor));
  return v;
}

std::vector<float> calibrate(const float* raw, int C, const std::string& kind, double temperature,
                             const std::uint8_t* present) {
  if (C < 1) throw Error("calibration: " + std::to_string(C) + " classes");
  if (!(temperature > 0) || !std::isfinite(temperature))
    throw Error("calibration: temperature " + std::to_string(temperature) + " is not a positive number");
  std::vector<double> z(static_cast<std::size_t>(C)), p(static_cast<std::size_t>(C));
  for (int c = 0; c < C; ++c) z[c] = scoreLogit(raw[c], kind);
  softmaxInto(z.data(), C, temperature, present, p.data(), -1);
  return std::vector<float>(p.begin(), p.end());
}

OutOfFold outOfFold(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes,
                    const std::string& classifier, const Params& params, int folds) {
  if (x.rows != y.size())
    throw Error("out-of-fold: " + std::to_string(x.rows) + " rows but " + std::to_string(y.size()) + " labels");
  const std::size_t n = x.rows, C = static_cast<std::size_t>(n_classes);
  OutOfFold o;
  o.fold = blockFolds(n, folds);  // throws on folds < 2 or > n
  o.raw.label.assign(n, -1);
  o.raw.scores.rows = n;
  o.raw.scores.cols = C;
  o.raw.scores.data.assign(n * C, 0.0f);
  o.present.assign(n * C, 0);
  const auto& info = ClassifierRegistry::instance().get(classifier);
  for (int f = 0; f < folds; ++f) {
    const auto [tr, te] = foldRows(o.fold, f);
    std::vector<std::uint8_t> seen(C, 0);
    for (auto i : tr) seen[static_cast<std::size_t>(y[i])] = 1;
    for (auto i : te) std::copy(seen.begin(), seen.end(), o.present.begin() + static_cast<std::ptrdiff_t>(i * C));
    bool one_class = true;
    for (auto i : tr) one_class = one_class && y[i] == y[tr.front()];
    if (one_class) {  // no classifier can be fitted: the only class it knows
      for (auto i : te) {
        o.raw.label[i] = y[tr.front()];
        o.raw.scores.data[i * C + static_cast<std::size_t>(y[tr.front()])] = 1.0f;
      }
      continue;
    }
    auto model = info.make(params);
    PredictionSet p;
    try {
      fitOnRows(*model, x, y, n_classes, tr);
      p = model->predict(selectRows(x, te));
    } catch (const Error& e) {
      throw Error("out-of-fold block " + std::to_string(f) + " of " + std::to_string(folds) + ": " + e.what());
    }
    if (p.label.size() != te.size() || p.scores.cols != C)
      throw Error("out-of-fold block " + std::to_string(f) + ": the classifier gave " +
                  std::to_string(p.label.size()) + " predictions of " + std::to_string(p.scores.cols) +
                  " classes for " + std::to_string(te.size()) + " rows");
    if (o.raw.score_kind.empty()) o.raw.score_kind = p.score_kind;
    if (p.score_kind != o.raw.score_kind)
      throw Error("out-of-fold: the folds' classifiers gave scores of kinds '" + o.raw.score_kind + "' and '" +
                  p.score_kind + "'");
    for (std::size_t k = 0; k < te.size(); ++k) {
      o.raw.label[te[k]] = p.label[k];
      std::copy(p.scores.row(k), p.scores.row(k) + C, o.raw.scores.row(te[k]));
    }
  }
  if (o.raw.score_kind.empty()) o.raw.score_kind = "probability";  // every fold held one class: one-hot
  return o;
}

TemperatureFit fitTemperature(const Matrix& raw, const std::string& kind, const std::vector<std::int32_t>& truth,
                              const std::vector<std::uint8_t>& present) {
  checkKind(kind);
  const std::size_t n = raw.rows, C = raw.cols;
  if (truth.size() != n || present.size() != n * C)
    throw Error("fitTemperature: " + std::to_string(n) + " rows, " + std::to_string(truth.size()) + " labels, " +
                std::to_string(present.size()) + " presence flags");
  std::vector<double> z;
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < n; ++i) {
    const auto t = truth[i];
    if (t < 0 || static_cast<std::size_t>(t) >= C) throw Error("fitTemperature: label outside the classes");
    if (!present[i * C + static_cast<std::size_t>(t)]) continue;  // unseen class: no T can help
    rows.push_back(i);
    for (std::size_t c = 0; c < C; ++c) z.push_back(scoreLogit(raw.data[i * C + c], kind));
  }
  TemperatureFit fit;
  fit.rows = rows.size();
  if (rows.empty()) return fit;
  std::vector<double> p(C);
  auto nll = [&](double logT) {
    const double T = std::pow(10.0, logT);
    double s = 0.0;
    for (std::size_t k = 0; k < rows.size(); ++k)
      s -= softmaxInto(z.data() + k * C, static_cast<int>(C), T, present.data() + rows[k] * C, p.data(),
                       truth[rows[k]]);
    return s / static_cast<double>(rows.size());
  };
  constexpr double lo = -3.0, hi = 3.0, step = 1.0 / 16;
  const int steps = static_cast<int>((hi - lo) / step);
  int best = 0;
  double best_v = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= steps; ++k) {
    const double v = nll(lo + k * step);
    if (v < best_v) {  // strict: ties keep the smaller T
      best_v = v;
      best = k;
    }
  }
  double a = lo + std::max(0, best - 1) * step, b = lo + std::min(steps, best + 1) * step;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double c1 = b - g * (b - a), c2 = a + g * (b - a), f1 = nll(c1), f2 = nll(c2);
  for (int it = 0; it < 60; ++it) {
    if (f1 <= f2) {
      b = c2;
      c2 = c1;
      f2 = f1;
      c1 = b - g * (b - a);
      f1 = nll(c1);
    } else {
      a = c1;
      c1 = c2;
      f1 = f2;
      c2 = a + g * (b - a);
      f2 = nll(c2);
    }
  }
  double logT = (a + b) / 2, v = nll(logT);
  if (best_v < v) {  // the grid point was better (flat or edge): keep it
    logT = lo + best * step;
    v = best_v;
  }
  fit.temperature = std::pow(10.0, logT);
  fit.fitted = true;
  fit.nll = v;
  fit.nll_at_1 = nll(0.0);
  return fit;
}

Calibration fitCalibration(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes,
                           const std::string& classifier, const Params& tuned_params, int folds) {
  Calibration cal;
  const std::size_t n = x.rows, C = static_cast<std::size_t>(n_classes);
  folds = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(std::max(folds, 0)), n));
  if (folds < 2) return cal;
  const OutOfFold o = outOfFold(x, y, n_classes, classifier, tuned_params, folds);
  cal.raw_kind = o.raw.score_kind;
  cal.fit = fitTemperature(o.raw.scores, o.raw.score_kind, y, o.present);
  cal.folds = folds;
  cal.cv_fold.assign(o.fold.begin(), o.fold.end());
  cal.cv.label = o.raw.label;
  cal.cv.score_kind = kCalibratedKind;
  cal.cv.scores.rows = n;
  cal.cv.scores.cols = C;
  cal.cv.scores.data.resize(n * C);
  for (std::size_t i = 0; i < n; ++i) {
    const auto p = calibrate(o.raw.scores.row(i), n_classes, o.raw.score_kind, cal.fit.temperature,
                             o.present.data() + i * C);
    std::copy(p.begin(), p.end(), cal.cv.scores.row(i));
  }
  return cal;
}

PredictionSet calibrateSet(const PredictionSet& raw, double temperature, const std::vector<std::uint8_t>& present) {
  const std::size_t n = raw.scores.rows, C = raw.scores.cols;
  if (present.size() != C)
    throw Error("calibration: " + std::to_string(present.size()) + " class flags for " + std::to_string(C) +
                " classes");
  PredictionSet out;
  out.label = raw.label;
  out.score_kind = kCalibratedKind;
  out.scores.rows = n;
  out.scores.cols = C;
  out.scores.data.resize(n * C);
  for (std::size_t i = 0; i < n; ++i) {
    const auto p = calibrate(raw.scores.row(i), static_cast<int>(C), raw.score_kind, temperature, present.data());
    std::copy(p.begin(), p.end(), out.scores.row(i));
  }
  return out;
}

}  // namespace semloc
