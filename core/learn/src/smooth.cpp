#include "semloc/smooth.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>

#include "semloc/error.hpp"
#include "semloc/metrics.hpp"

namespace semloc {

namespace {

void checkChainArgs(const std::vector<std::int32_t>& labels, int n_classes, double prior, const char* who) {
  if (n_classes < 1) throw Error(std::string(who) + ": n_classes " + std::to_string(n_classes) + " is not positive");
  if (!std::isfinite(prior) || prior < 0)
    throw Error(std::string(who) + ": prior " + std::to_string(prior) + " must be finite and >= 0");
  for (std::size_t t = 0; t < labels.size(); ++t)
    if (labels[t] >= n_classes)
      throw Error(std::string(who) + ": label " + std::to_string(labels[t]) + " at position " + std::to_string(t) +
                  " is outside the " + std::to_string(n_classes) + " classes");
}

void normalizeOrUniform(double* v, int n) {
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += v[i];
  if (sum > 0 && std::isfinite(sum)) {
    for (int i = 0; i < n; ++i) v[i] /= sum;
  } else {
    for (int i = 0; i < n; ++i) v[i] = 1.0 / n;
  }
}

}  // namespace

const std::vector<std::string>& smoothingMethods() {
  static const std::vector<std::string> m{"hmm", "window"};
  return m;
}

void checkSmoothingMethod(const std::string& method) {
  const auto& m = smoothingMethods();
  if (method == "none" || std::find(m.begin(), m.end(), method) != m.end()) return;
  std::string known;
  for (const auto& n : m) known += n + ", ";
  throw Error("unknown smoothing method '" + method + "' (known: " + known + "none)");
}

const std::vector<std::string>& transitionModels() {
  static const std::vector<std::string> m{"stay", "symmetric", "directed"};
  return m;
}

std::vector<double> transitionMatrix(const std::vector<std::int32_t>& labels, int n_classes, double prior,
                                     const std::string& model) {
  checkChainArgs(labels, n_classes, prior, "transitionMatrix");
  const auto& known = transitionModels();
  if (std::find(known.begin(), known.end(), model) == known.end())
    throw Error("unknown transition model '" + model + "' (known: stay, symmetric, directed)");
  const auto n = static_cast<std::size_t>(n_classes);
  if (model == "stay") {
    double pairs = 0.0, moves = 0.0;
    for (std::size_t t = 1; t < labels.size(); ++t)
      if (labels[t - 1] >= 0 && labels[t] >= 0) {
        pairs += 1.0;
        moves += labels[t - 1] != labels[t];
      }
    const double m = pairs + 2 * prior > 0 ? (moves + prior) / (pairs + 2 * prior) : 0.5;
    std::vector<double> a(n * n, n > 1 ? m / static_cast<double>(n - 1) : 0.0);
    for (std::size_t i = 0; i < n; ++i) a[i * n + i] = n > 1 ? 1.0 - m : 1.0;
    return a;
  }
  std::vector<double> a(n * n, prior);
  for (std::size_t t = 1; t < labels.size(); ++t)
    if (labels[t - 1] >= 0 && labels[t] >= 0) {
      const auto i = static_cast<std::size_t>(labels[t - 1]), j = static_cast<std::size_t>(labels[t]);
      a[i * n + j] += 1.0;
      if (model == "symmetric") a[j * n + i] += 1.0;
    }
  for (std::size_t i = 0; i < n; ++i) normalizeOrUniform(a.data() + i * n, n_classes);
  return a;
}

std::vector<double> initialDistribution(const std::vector<std::int32_t>& labels, int n_classes, double prior) {
  checkChainArgs(labels, n_classes, prior, "initialDistribution");
  std::vector<double> pi(static_cast<std::size_t>(n_classes), prior);
  for (auto l : labels)
    if (l >= 0) pi[static_cast<std::size_t>(l)] += 1.0;
  normalizeOrUniform(pi.data(), n_classes);
  return pi;
}

std::vector<double> scoresToDistribution(const float* scores, int C, const std::string& score_kind, double floor) {
  if (C < 1) throw Error("scoresToDistribution: " + std::to_string(C) + " classes");
  if (!std::isfinite(floor) || floor < 0 || floor >= 1)
    throw Error("scoresToDistribution: floor " + std::to_string(floor) + " is outside [0, 1)");
  const bool votes = score_kind == "votes";
  if (!votes && score_kind != "calibrated" && score_kind != "probability" && score_kind != "neighbour_fraction")
    throw Error("scoresToDistribution: unknown score kind '" + score_kind +
                "' (known: calibrated, votes, probability, neighbour_fraction)");
  std::vector<double> e(static_cast<std::size_t>(C));
  for (int c = 0; c < C; ++c) {
    const double v = scores[c];
    if (!std::isfinite(v) || v < 0)
      throw Error("scoresToDistribution: score " + std::to_string(v) + " of class " + std::to_string(c) + " (" +
                  score_kind + ") is negative or not finite");
    e[static_cast<std::size_t>(c)] = v;
  }
  if (votes) normalizeOrUniform(e.data(), C);
  for (auto& v : e) v = std::max(v, floor);
  normalizeOrUniform(e.data(), C);
  return e;
}

// ------------------------------------------------------------ OnlineSmoother

OnlineSmoother::OnlineSmoother(const std::string& method, int n_classes, std::vector<double> transition,
                               std::vector<double> initial, const SmoothOptions& options)
    : method_(method), n_(n_classes), a_(std::move(transition)), pi_(std::move(initial)), o_(options) {
  const std::string who = "smoother '" + method_ + "': ";
  checkSmoothingMethod(method_);
  if (n_ < 1) throw Error(who + std::to_string(n_) + " classes");
  const auto n = static_cast<std::size_t>(n_);
  if (a_.size() != n * n)
    throw Error(who + "transition matrix has " + std::to_string(a_.size()) + " values, expected " +
                std::to_string(n * n));
  if (pi_.size() != n)
    throw Error(who + "initial distribution has " + std::to_string(pi_.size()) + " values, expected " +
                std::to_string(n));
  auto checkDistribution = [&](const double* v, const std::string& what) {
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(v[i]) || v[i] < 0) throw Error(who + what + " has a negative or non-finite value");
      sum += v[i];
    }
    if (std::abs(sum - 1.0) > 1e-6) throw Error(who + what + " sums to " + std::to_string(sum) + ", not 1");
  };
  for (std::size_t i = 0; i < n; ++i) checkDistribution(a_.data() + i * n, "transition row " + std::to_string(i));
  checkDistribution(pi_.data(), "initial distribution");
  if (o_.window < 1) throw Error(who + "window " + std::to_string(o_.window) + " must be at least 1");
  if (o_.emission != "posterior" && o_.emission != "likelihood")
    throw Error(who + "emission '" + o_.emission + "' is not one of posterior, likelihood");
  if (!std::isfinite(o_.floor) || o_.floor < 0 || o_.floor >= 1.0 / n_)
    throw Error(who + "floor " + std::to_string(o_.floor) + " is outside [0, 1/" + std::to_string(n_) + ")");
  alpha_.assign(n, 0.0);
}

void OnlineSmoother::reset() {
  started_ = false;
  std::fill(alpha_.begin(), alpha_.end(), 0.0);
  recent_.clear();
}

std::string OnlineSmoother::outputKind(const std::string& input_kind) const {
  if (method_ == "hmm") return "hmm_filtered";
  if (method_ == "window") return "window_votes";
  return input_kind;
}

SmoothStep OnlineSmoother::step(const float* scores, std::int32_t raw_label, const std::string& score_kind) {
  const auto n = static_cast<std::size_t>(n_);
  SmoothStep out;
  out.scores.resize(n);
  if (method_ == "none") {
    out.label = raw_label;
    std::copy(scores, scores + n, out.scores.begin());
    started_ = true;
    return out;
  }
  if (method_ == "window") {
    if (raw_label < 0 || raw_label >= n_)
      throw Error("smoother 'window': raw label " + std::to_string(raw_label) + " is outside the " +
                  std::to_string(n_) + " classes");
    recent_.push_back(raw_label);
    while (recent_.size() > static_cast<std::size_t>(o_.window)) recent_.pop_front();
    std::vector<std::size_t> count(n, 0), last(n, 0);
    for (std::size_t k = 0; k < recent_.size(); ++k) {
      const auto c = static_cast<std::size_t>(recent_[k]);
      ++count[c];
      last[c] = k;
    }
    std::size_t best = static_cast<std::size_t>(recent_.back());
    for (std::size_t c = 0; c < n; ++c)
      if (count[c] > count[best] || (count[c] == count[best] && last[c] > last[best])) best = c;
    out.label = static_cast<std::int32_t>(best);
    for (std::size_t c = 0; c < n; ++c)
      out.scores[c] = static_cast<float>(static_cast<double>(count[c]) / static_cast<double>(recent_.size()));
    started_ = true;
    return out;
  }
  // hmm: causal forward filter
  const bool likelihood = o_.emission == "likelihood";
  std::vector<double> e = scoresToDistribution(scores, n_, score_kind, likelihood ? 0.0 : o_.floor);
  if (likelihood) {  // p(c | x) / p(c): a scaled likelihood p(x | c) / p(x); then the floor
    for (std::size_t j = 0; j < n; ++j) e[j] = pi_[j] > 0 ? e[j] / pi_[j] : 0.0;
    normalizeOrUniform(e.data(), n_);
    for (auto& v : e) v = std::max(v, o_.floor);
    normalizeOrUniform(e.data(), n_);
  }
  std::vector<double> next(n, 0.0);
  if (started_) {
    for (std::size_t i = 0; i < n; ++i) {
      const double ai = alpha_[i];
      const double* row = a_.data() + i * n;
      for (std::size_t j = 0; j < n; ++j) next[j] += row[j] * ai;
    }
  } else {
    next = pi_;
  }
  double sum = 0.0;
  for (std::size_t j = 0; j < n; ++j) sum += next[j] *= e[j];
  if (!(sum > 0) && started_) {  // vanished (floor 0 and impossible transitions): restart here
    sum = 0.0;
    for (std::size_t j = 0; j < n; ++j) sum += next[j] = pi_[j] * e[j];
  }
  if (!(sum > 0)) {
    next = e;  // sums to 1
    sum = 1.0;
  }
  for (std::size_t j = 0; j < n; ++j) next[j] /= sum;
  alpha_ = std::move(next);
  started_ = true;
  std::size_t best = 0;
  for (std::size_t j = 1; j < n; ++j)
    if (alpha_[j] > alpha_[best]) best = j;
  out.label = static_cast<std::int32_t>(best);
  for (std::size_t j = 0; j < n; ++j) out.scores[j] = static_cast<float>(alpha_[j]);
  return out;
}

// ------------------------------------------------------------ sequences

PredictionSet smoothSequence(const PredictionSet& p, const std::vector<std::size_t>& order,
                             const std::string& method, const std::vector<double>& transition,
                             const std::vector<double>& initial, const SmoothOptions& options,
                             const std::vector<bool>& reset_before) {
  const std::size_t rows = p.scores.rows, C = p.scores.cols;
  if (p.label.size() != rows || p.scores.data.size() != rows * C)
    throw Error("smoothSequence: " + std::to_string(p.label.size()) + " labels for a " + std::to_string(rows) +
                " x " + std::to_string(C) + " score matrix of " + std::to_string(p.scores.data.size()) + " values");
  if (order.size() != rows)
    throw Error("smoothSequence: frame order has " + std::to_string(order.size()) + " entries for " +
                std::to_string(rows) + " rows");
  std::vector<bool> seen(rows, false);
  for (auto r : order) {
    if (r >= rows || seen[r])
      throw Error("smoothSequence: frame order is not a permutation of the " + std::to_string(rows) +
                  " rows (entry " + std::to_string(r) + ")");
    seen[r] = true;
  }
  if (!reset_before.empty() && reset_before.size() != order.size())
    throw Error("smoothSequence: " + std::to_string(reset_before.size()) + " reset flags for " +
                std::to_string(order.size()) + " frames");
  OnlineSmoother s(method, static_cast<int>(C), transition, initial, options);
  PredictionSet out;
  out.score_kind = s.outputKind(p.score_kind);
  out.label.assign(rows, -1);
  out.scores.rows = rows;
  out.scores.cols = C;
  out.scores.data.assign(rows * C, 0.0f);
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (!reset_before.empty() && reset_before[k]) s.reset();
    const std::size_t r = order[k];
    SmoothStep st = s.step(p.scores.row(r), p.label[r], p.score_kind);
    out.label[r] = st.label;
    std::copy(st.scores.begin(), st.scores.end(), out.scores.row(r));
  }
  return out;
}

std::vector<std::size_t> frameOrder(const std::vector<std::optional<double>>& timestamps) {
  std::vector<std::size_t> order(timestamps.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::optional<std::size_t> with, without;
  for (std::size_t i = 0; i < timestamps.size(); ++i) {
    if (timestamps[i]) {
      if (!std::isfinite(*timestamps[i]))
        throw Error("frame " + std::to_string(i) + ": timestamp is not a finite number");
      if (!with) with = i;
    } else if (!without) {
      without = i;
    }
  }
  if (with && without)
    throw Error("timestamps: some frames have one and others do not (frame " + std::to_string(*with) +
                " has, frame " + std::to_string(*without) + " has not); give every frame a timestamp or none");
  if (with)
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return *timestamps[a] < *timestamps[b]; });
  return order;
}

std::vector<bool> resetsAtGaps(const std::vector<std::optional<double>>& timestamps,
                               const std::vector<std::size_t>& order, double gap) {
  std::vector<bool> r(order.size(), false);
  if (!(gap > 0)) return r;
  for (std::size_t k = 1; k < order.size(); ++k) {
    if (order[k] >= timestamps.size() || order[k - 1] >= timestamps.size())
      throw Error("resetsAtGaps: frame order refers to frame " + std::to_string(std::max(order[k], order[k - 1])) +
                  " of " + std::to_string(timestamps.size()));
    const auto& a = timestamps[order[k - 1]];
    const auto& b = timestamps[order[k]];
    if (a && b && *b - *a > gap) r[k] = true;
  }
  return r;
}

// ------------------------------------------------------------ choosing by CV

namespace {

std::vector<std::string> splitList(const std::string& text, const std::string& option) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (true) {
    const std::size_t b = text.find(',', a);
    std::string item = text.substr(a, b == std::string::npos ? std::string::npos : b - a);
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    if (item.empty()) throw Error(option + " '" + text + "': an empty value in the list");
    out.push_back(item);
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return out;
}

/// A plain decimal number: digits, at most one point, an optional exponent.
bool plainNumber(const std::string& s, double& v) {
  std::size_t i = 0, digits = 0;
  while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    std::size_t e = 0;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++e;
    if (e == 0) return false;
  }
  if (i != s.size()) return false;
  v = std::strtod(s.c_str(), nullptr);
  return std::isfinite(v);
}

struct Candidate {
  SmoothOptions o;
  double accuracy = 0.0, balanced = 0.0;
};

/// Pooled out-of-fold metrics of labels against the training truth.
void score(const std::vector<std::int32_t>& truth, const std::vector<std::int32_t>& pred, int C, double& acc,
           double& bal) {
  const Metrics m = computeMetrics(truth, pred, static_cast<std::size_t>(C));
  acc = m.accuracy;
  bal = m.balanced_accuracy.value_or(0.0);
}

/// The smoothed out-of-fold labels of one candidate (see chooseSmoothing).
std::vector<std::int32_t> smoothOutOfFold(const std::string& method, const SmoothOptions& o, const ModelInfo& info,
                                          const Calibration& cal) {
  const int C = static_cast<int>(info.classes.size());
  const std::size_t n = info.train_labels.size(), Cs = static_cast<std::size_t>(C);
  std::vector<std::int32_t> out(n, -1);
  for (int f = 0; f < cal.folds; ++f) {
    std::vector<std::int32_t> outside = info.train_labels;
    for (std::size_t i = 0; i < n; ++i)
      if (cal.cv_fold[i] == f) outside[i] = -1;
    OnlineSmoother s(method, C, transitionMatrix(outside, C, o.prior, o.transition),
                     initialDistribution(outside, C, o.prior), o);
    for (std::size_t i = 0; i < n; ++i)
      if (cal.cv_fold[i] == f) out[i] = s.step(cal.cv.scores.data.data() + i * Cs, cal.cv.label[i], cal.cv.score_kind).label;
  }
  return out;
}

}  // namespace

std::vector<std::string> parseTransitionList(const std::string& text, const std::string& option) {
  auto items = splitList(text, option);
  const auto& known = transitionModels();
  for (const auto& t : items)
    if (std::find(known.begin(), known.end(), t) == known.end())
      throw Error(option + " '" + text + "': '" + t + "' is not a transition model (stay, symmetric, directed)");
  return items;
}

std::vector<std::string> parseEmissionList(const std::string& text, const std::string& option) {
  auto items = splitList(text, option);
  for (const auto& t : items)
    if (t != "posterior" && t != "likelihood")
      throw Error(option + " '" + text + "': '" + t + "' is not an emission (posterior, likelihood)");
  return items;
}

std::vector<double> parseNumberList(const std::string& text, const std::string& option, bool below_one) {
  std::vector<double> out;
  for (const auto& t : splitList(text, option)) {
    double v = 0.0;
    if (!plainNumber(t, v) || v < 0 || (below_one && v >= 1))
      throw Error(option + " '" + text + "': '" + t + "' is not a plain number " +
                  (below_one ? "in [0, 1)" : ">= 0"));
    out.push_back(v);
  }
  return out;
}

std::vector<int> parseWindowList(const std::string& text, const std::string& option) {
  std::vector<int> out;
  for (const auto& t : splitList(text, option)) {
    bool ok = !t.empty() && t.size() <= 6 && t[0] != '0';
    for (char ch : t) ok = ok && std::isdigit(static_cast<unsigned char>(ch));
    if (!ok) throw Error(option + " '" + text + "': '" + t + "' is not a decimal integer >= 1 (at most 999999)");
    out.push_back(std::stoi(t));
  }
  return out;
}

SmoothChoice chooseSmoothing(const std::string& method, const ModelInfo& info, const SmoothGrid& grid) {
  checkSmoothingMethod(method);
  const int C = static_cast<int>(info.classes.size());
  if (C < 1) throw Error("smoothing: the model has no classes");
  if (info.train_labels.size() < 2)
    throw Error("the model has " + std::to_string(info.train_labels.size()) +
                " training frame(s); smoothing needs at least 2 to learn transitions");
  std::vector<Candidate> cands;
  if (method == "hmm") {
    std::vector<double> floors;
    for (double f : grid.floor)
      if (f < 1.0 / C) floors.push_back(f);
    if (floors.empty())
      throw Error("smoothing: no --floor value is below 1/" + std::to_string(C) + " for the " + std::to_string(C) +
                  " classes");
    for (const auto& em : grid.emission)
      for (const auto& t : grid.transition)
        for (double p : grid.prior)
          for (double f : floors) {
            Candidate c;
            c.o.emission = em;
            c.o.transition = t;
            c.o.prior = p;
            c.o.floor = f;
            cands.push_back(c);
          }
  } else if (method == "window") {
    for (int w : grid.window) {
      Candidate c;
      c.o.window = w;
      cands.push_back(c);
    }
  } else {
    cands.emplace_back();
  }
  if (cands.empty()) throw Error("smoothing: an empty grid of candidates");
  SmoothChoice out;
  out.method = method;
  out.cv = nullptr;
  const Calibration* cal = info.calibration && info.calibration->folds > 0 ? &*info.calibration : nullptr;
  std::size_t best = 0;
  if (cal) {
    const auto& truth = info.train_labels;
    Json cv = Json::object();
    cv["folds"] = cal->folds;
    cv["metric"] = "balanced_accuracy";
    cv["frames"] = truth.size();
    cv["temperature"] = cal->fit.temperature;
    double acc = 0.0, bal = 0.0;
    score(truth, cal->cv.label, C, acc, bal);
    cv["raw"] = {{"accuracy", acc}, {"balanced_accuracy", bal}};
    Json rows = Json::array();
    for (std::size_t k = 0; k < cands.size(); ++k) {
      auto& c = cands[k];
      score(truth, smoothOutOfFold(method, c.o, info, *cal), C, c.accuracy, c.balanced);
      Json r = method == "hmm"      ? Json{{"emission", c.o.emission},
                                          {"transition", c.o.transition},
                                          {"prior", c.o.prior},
                                          {"floor", c.o.floor}}
               : method == "window" ? Json{{"window", c.o.window}}
                                    : Json::object();
      r["accuracy"] = c.accuracy;
      r["balanced_accuracy"] = c.balanced;
      rows.push_back(r);
      if (k > 0 && (c.balanced > cands[best].balanced ||
                    (c.balanced == cands[best].balanced && c.accuracy > cands[best].accuracy)))
        best = k;
    }
    // hmm: the raw labels are a candidate too (window has them as window 1):
    // a filter no better out of fold than no filter is not used
    out.passthrough = method == "hmm" && cands.size() > 1 &&
                      !(cands[best].balanced > bal || (cands[best].balanced == bal && cands[best].accuracy > acc));
    cv["passthrough"] = out.passthrough;
    cv["best_filter"] = rows[best];
    cv["chosen"] = out.passthrough ? Json{{"raw", true}, {"accuracy", acc}, {"balanced_accuracy", bal}} : rows[best];
    cv["grid"] = rows;
    out.cv = cv;
  } else if (cands.size() > 1) {
    throw Error("smoothing " + method + ": " + std::to_string(cands.size()) +
                " candidates to choose among, but the model has no out-of-fold predictions (trained by an older "
                "semloc, or with --calibration-folds 0): retrain it, or give one value each of --emission, "
                "--transition, --prior and --floor (hmm) or --window (window)");
  }
  out.options = cands[best].o;
  out.tuned = cands.size() > 1;
  out.transition = transitionMatrix(info.train_labels, C, out.options.prior, out.options.transition);
  out.initial = initialDistribution(info.train_labels, C, out.options.prior);
  return out;
}

OnlineSmoother makeSmoother(const SmoothChoice& c, int n_classes) {
  return OnlineSmoother(c.filterMethod(), n_classes, c.transition, c.initial, c.options);
}

namespace {
std::string g4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
}  // namespace

std::string describeOptions(const SmoothChoice& c) {
  const auto& o = c.options;
  const std::string what = c.method == "window" ? "window " + std::to_string(o.window)
                           : c.method == "hmm"  ? "emission " + o.emission + ", transition " + o.transition +
                                                     ", prior " + g4(o.prior) + ", floor " + g4(o.floor)
                                                : "";
  if (what.empty()) return "";
  return c.passthrough ? " (no filter beat the raw labels out of fold: passed through; best filter " + what + ")"
                       : " (" + what + ")";
}

std::string describeCv(const SmoothChoice& c) {
  if (c.cv.is_null()) return "";
  return std::string(c.tuned ? "chosen" : "evaluated") + " by " + c.cv["folds"].dump() +
         "-block cross-validation on the " + c.cv["frames"].dump() + " training frames: balanced accuracy " +
         g4(c.cv["raw"]["balanced_accuracy"].get<double>()) + " out of fold -> " +
         g4(c.cv["chosen"]["balanced_accuracy"].get<double>()) + " smoothed (" + std::to_string(c.cv["grid"].size()) +
         " candidates)";
}

}  // namespace semloc
