// linear: a linear classifier from liblinear (Fan, Chang, Hsieh, Wang, Lin,
// JMLR 9, 2008; Debian's liblinear 2.3), for encodings a histogram kernel does
// not fit: signed (vlad, fisher) and wide (K*D*cells, 100k+ dims) ones.
//
//   decision_c(x) = w_c . x + b_c   per class c the solver trained (solver):
//     l2r_l2loss_svc_dual (default)  L2-regularized squared-hinge SVC, dual coordinate descent, one-vs-rest
//                                    (liblinear -s 1; scikit-learn's LinearSVC with loss='squared_hinge',
//                                    dual=True, which wraps liblinear)
//     l2r_l2loss_svc                 the same problem, primal trust-region Newton (-s 2)
//     l2r_l1loss_svc_dual            L2-regularized hinge SVC, dual (-s 3)
//     mcsvm_cs                       Crammer-Singer multi-class SVC (-s 4)
//     l2r_lr, l2r_lr_dual            L2-regularized logistic regression, primal / dual (-s 0 / -s 7)
//     l1r_l2loss_svc, l1r_lr         L1-regularized squared-hinge SVC / logistic regression (-s 5 / -s 6):
//                                    sparse weights
//   One-vs-rest (all but mcsvm_cs): class c's problem is c (+1) against the
//   others (-1); two classes are one problem, w_1 = -w_0, b_1 = -b_0 (as
//   liblinear's get_decfun_coef). bias > 0 appends the constant feature
//   `bias` to every row (liblinear -B; its weight is regularized like the
//   others, as LinearSVC's intercept_scaling): b_c = bias * w_c[D]; bias = 0:
//   no such feature, b_c = 0. class_weight=balanced: C of class c's rows
//   C * n / (n_present_classes * n_c) (liblinear -wi; in one-vs-rest the
//   negative rows of class c's problem keep C, as in liblinear).
//   eps: liblinear's stopping tolerance (-e), whose meaning is the solver's;
//   0 (default) = liblinear train's default for the solver (0.1 for the dual
//   solvers -s 1, 3, 4, 7; 0.01 for -s 0, 2, 5, 6). The lines liblinear
//   prints with WARNING (e.g. its dual solvers' "reaching max number of
//   iterations", at 1000 passes) are kept, each once, in fit_info
//   "liblinear_messages"; its progress lines are dropped.
//
// label: the argmax of the decision values over the classes trained, ties to
// the smaller class index; scores "decision" (C per row: decision_c, 0 for
// classes absent from training). train calibrates them (calibration.hpp) like
// svm's, so smooth and localize take the model as any other.
//
// C: with cv_folds >= 2 every C of c_grid is scored by cv_folds-fold CV on the
// training rows by pooled accuracy, folds makeFolds(y, n, cv_folds, cv_split,
// seed) (validation.hpp) exactly as svm's (blocks: contiguous runs of frames,
// the default; a training part of one class predicts it; ties: smaller C);
// cv_folds = 0 uses C. fit_info: solver, C, bias, eps (the one used),
// class_weight, nonzeros (of the training rows), n_labels, cv {folds, split,
// seed, metric, grid: [{C, accuracy}]}, cv_accuracy.
//
// Determinism: liblinear's coordinate-descent solvers (-s 1, 3, 4, 5, 6, 7)
// visit the rows in an order drawn with the C library's rand(), one global
// state per process. Every liblinear train() here runs under one process-wide
// mutex right after srand(seed): the same data, parameters and seed give the
// same weights bit for bit whatever the thread count (liblinear itself is
// single-threaded; its BLAS calls, in the primal solvers, are reference BLAS).
// Nothing else in semloc calls rand() while a stage trains, except svm with
// probability=true (its own srand(seed) before libsvm's training).
//
// Memory: liblinear takes rows as sparse feature_node arrays (int index, double
// value: 16 bytes per nonzero, plus two nodes per row for the bias and the
// end). They are built once from the training rows (zeros skipped) and shared
// by every fold of the search and the final fit (a fold is an array of row
// pointers): peak ~ 16 * nonzeros + the float32 rows themselves (4 * N * D) +
// liblinear's working set (8 * D per class being solved, 8 * D * n_labels for
// the model's weights; the L1 solvers also copy the rows once, column-wise).
// Prediction is dense: N * n_labels * D multiply-adds, rows in parallel.
//
// Saved in /model: weights float32[n_labels, dim + 1] (row j: w of class
// class_index[j], then b; the decision is computed from these float32 values in
// double, so a loaded model predicts exactly as the fitted one),
// class_index int32[n_labels] (liblinear's label order: first appearance in the
// training rows; values index /classes); attributes solver (string), C, bias,
// eps (float64), dim, n_classes (int64).
#include <linear.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/parallel.hpp"
#include "semloc/plugins.hpp"
#include "semloc/registry.hpp"
#include "semloc/validation.hpp"

namespace semloc {
namespace {

constexpr const char* kOwner = "classifier linear";

struct Solver {
  const char* name;
  int type;
  double default_eps;  // liblinear train's -e default for it
};

constexpr Solver kSolvers[] = {
    {"l2r_l2loss_svc_dual", L2R_L2LOSS_SVC_DUAL, 0.1}, {"l2r_l2loss_svc", L2R_L2LOSS_SVC, 0.01},
    {"l2r_l1loss_svc_dual", L2R_L1LOSS_SVC_DUAL, 0.1}, {"mcsvm_cs", MCSVM_CS, 0.1},
    {"l2r_lr", L2R_LR, 0.01},                          {"l2r_lr_dual", L2R_LR_DUAL, 0.1},
    {"l1r_l2loss_svc", L1R_L2LOSS_SVC, 0.01},          {"l1r_lr", L1R_LR, 0.01},
};

std::string solverNames() {
  std::string out;
  for (const auto& s : kSolvers) out += std::string(out.empty() ? "" : ", ") + s.name;
  return out;
}

const Solver& parseSolver(const std::string& name) {
  for (const auto& s : kSolvers)
    if (name == s.name) return s;
  throw Error(std::string(kOwner) + ": solver '" + name + "' is not one of " + solverNames());
}

// liblinear's rand() order and its print hook are process-wide: one training at a time.
std::mutex& liblinearMutex() {
  static std::mutex m;
  return m;
}
std::string& liblinearMessages() {
  static std::string s;
  return s;
}
void captureMessage(const char* text) { liblinearMessages() += text; }

struct ModelDeleter {
  void operator()(::model* m) const { free_and_destroy_model(&m); }
};

/// The training rows in liblinear's format, built once: the nonzeros of row i
/// (index 1..D), then {D+1: bias} when bias > 0, then {-1}.
class SparseRows {
 public:
  SparseRows(const Matrix& x, double bias) : start_(x.rows + 1, 0) {
    const std::size_t n = x.rows, extra = bias > 0.0 ? 2 : 1;
    std::vector<std::size_t> nnz(n, 0);
    parallelFor(n, [&](std::size_t i) {
      const float* r = x.row(i);
      std::size_t c = 0;
      for (std::size_t d = 0; d < x.cols; ++d) c += r[d] != 0.0f;
      nnz[i] = c;
    });
    for (std::size_t i = 0; i < n; ++i) {
      start_[i + 1] = start_[i] + nnz[i] + extra;
      nonzeros_ += nnz[i];
    }
    nodes_.resize(start_[n]);
    parallelFor(n, [&](std::size_t i) {
      const float* r = x.row(i);
      feature_node* o = nodes_.data() + start_[i];
      for (std::size_t d = 0; d < x.cols; ++d)
        if (r[d] != 0.0f) *o++ = feature_node{static_cast<int>(d + 1), static_cast<double>(r[d])};
      if (bias > 0.0) *o++ = feature_node{static_cast<int>(x.cols + 1), bias};
      *o = feature_node{-1, 0.0};
    });
  }
  feature_node* row(std::size_t i) { return nodes_.data() + start_[i]; }
  std::size_t nonzeros() const { return nonzeros_; }

 private:
  std::vector<std::size_t> start_;
  std::vector<feature_node> nodes_;
  std::size_t nonzeros_ = 0;
};

/// A trained linear model: row j of w (dim + 1 floats) is class label[j]'s
/// weights then its intercept.
struct Weights {
  std::vector<std::int32_t> label;
  std::vector<float> w;
};

double dot(const float* w, const float* x, std::size_t dim) {
  double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::size_t i = 0;
  for (; i + 8 <= dim; i += 8)
    for (std::size_t l = 0; l < 8; ++l) acc[l] += static_cast<double>(w[i + l]) * static_cast<double>(x[i + l]);
  for (std::size_t l = 0; i < dim; ++i, ++l) acc[l] += static_cast<double>(w[i]) * static_cast<double>(x[i]);
  double s = 0.0;
  for (double a : acc) s += a;
  return s;
}

/// Decision values of row x (C values, 0 for classes without weights) and the argmax label.
std::int32_t decide(const Weights& m, const float* x, std::size_t dim, float* scores, int n_classes) {
  std::vector<double> dec(static_cast<std::size_t>(n_classes), 0.0);
  std::vector<std::uint8_t> has(static_cast<std::size_t>(n_classes), 0);
  for (std::size_t j = 0; j < m.label.size(); ++j) {
    const float* w = m.w.data() + j * (dim + 1);
    dec[m.label[j]] = dot(w, x, dim) + static_cast<double>(w[dim]);
    has[m.label[j]] = 1;
  }
  std::int32_t best = -1;
  for (int c = 0; c < n_classes; ++c) {
    if (scores) scores[c] = static_cast<float>(dec[c]);
    if (has[c] && (best < 0 || dec[c] > dec[best])) best = c;
  }
  return best;
}

struct Options {
  const Solver* solver = &kSolvers[0];
  double C = 1.0, bias = 1.0, eps = 0.0;
  int cv_folds = 5;
  std::string cv_split = "blocks";
  std::vector<double> c_grid;
  bool balanced = false;
  std::uint64_t seed = 1;
  double effectiveEps() const { return eps > 0.0 ? eps : solver->default_eps; }
};

class Linear final : public Classifier {
 public:
  explicit Linear(const Params& params) {
    o_.solver = &parseSolver(params.str("solver"));
    o_.C = params.num("C");
    o_.bias = params.num("bias");
    o_.eps = params.num("eps");
    o_.cv_folds = static_cast<int>(params.integer("cv_folds"));
    o_.cv_split = params.str("cv_split");
    checkFoldSplit(o_.cv_split, std::string(kOwner) + ": cv_split");
    o_.c_grid = parseGrid(params.str("c_grid"), kOwner, "c_grid");
    const auto cw = params.str("class_weight");
    if (cw != "none" && cw != "balanced")
      throw Error(std::string(kOwner) + ": class_weight '" + cw + "' is not one of none, balanced");
    o_.balanced = cw == "balanced";
    o_.seed = static_cast<std::uint64_t>(params.integer("seed"));
    if (!(o_.C > 0.0) || !std::isfinite(o_.C)) throw Error(std::string(kOwner) + ": C must be > 0");
    if (!(o_.bias >= 0.0) || !std::isfinite(o_.bias))
      throw Error(std::string(kOwner) + ": bias must be >= 0 (0: no bias term)");
    if (!(o_.eps >= 0.0) || !std::isfinite(o_.eps))
      throw Error(std::string(kOwner) + ": eps must be >= 0 (0: liblinear's default for the solver)");
    if (o_.cv_folds < 0 || o_.cv_folds == 1)
      throw Error(std::string(kOwner) + ": cv_folds must be 0 (no search) or >= 2, got " +
                  std::to_string(o_.cv_folds));
  }

  void fit(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes) override {
    checkTrainingData(x, y, n_classes);
    n_classes_ = n_classes;
    dim_ = x.cols;
    const std::size_t n = x.rows;
    SparseRows rows(x, o_.bias);
    info_ = Json::object();
    messages_.clear();
    double C = o_.C;
    if (o_.cv_folds >= 2) {
      const auto fold = makeFolds(y, n_classes, o_.cv_folds, o_.cv_split, o_.seed);
      Json grid = Json::array();
      double best_acc = -1.0;
      for (double c : o_.c_grid) {
        std::vector<std::int32_t> pred(n, -1);
        for (int f = 0; f < o_.cv_folds; ++f) {
          const FoldRows part = foldRows(fold, f);
          bool one_class = true;
          for (auto i : part.train) one_class = one_class && y[i] == y[part.train.front()];
          if (one_class) {
            for (auto i : part.test) pred[i] = y[part.train.front()];
            continue;
          }
          const Weights m = train(rows, part.train, y, n_classes, c);
          parallelFor(part.test.size(), [&](std::size_t t) {
            pred[part.test[t]] = decide(m, x.row(part.test[t]), dim_, nullptr, n_classes);
          });
        }
        std::size_t correct = 0;
        for (std::size_t i = 0; i < n; ++i) correct += pred[i] == y[i];
        const double acc = static_cast<double>(correct) / static_cast<double>(n);
        grid.push_back({{"C", c}, {"accuracy", acc}});
        if (acc > best_acc || (acc == best_acc && c < C)) {
          best_acc = acc;
          C = c;
        }
      }
      info_["cv"] = {{"folds", o_.cv_folds},
                     {"split", o_.cv_split},
                     {"seed", o_.seed},
                     {"metric", "accuracy"},
                     {"grid", grid}};
      info_["cv_accuracy"] = best_acc;
    }
    C_ = C;
    std::vector<std::size_t> all(n);
    for (std::size_t i = 0; i < n; ++i) all[i] = i;
    model_ = train(rows, all, y, n_classes, C_);
    info_["solver"] = o_.solver->name;
    info_["C"] = C_;
    info_["bias"] = o_.bias;
    info_["eps"] = o_.effectiveEps();
    info_["class_weight"] = o_.balanced ? "balanced" : "none";
    info_["nonzeros"] = rows.nonzeros();
    info_["n_labels"] = model_.label.size();
    if (!messages_.empty()) info_["liblinear_messages"] = messages_;
  }

  PredictionSet predict(const Matrix& x) const override {
    if (model_.label.empty()) throw Error(std::string(kOwner) + ": predict before fit/load");
    if (x.cols != dim_)
      throw Error(std::string(kOwner) + ": rows of dimension " + std::to_string(x.cols) +
                  ", the model has dimension " + std::to_string(dim_));
    checkValues(x);
    PredictionSet out;
    out.label.assign(x.rows, -1);
    out.scores.rows = x.rows;
    out.scores.cols = static_cast<std::size_t>(n_classes_);
    out.scores.data.assign(out.scores.rows * out.scores.cols, 0.0f);
    out.score_kind = "decision";
    parallelFor(x.rows, [&](std::size_t r) {
      out.label[r] = decide(model_, x.row(r), dim_, out.scores.row(r), n_classes_);
    });
    return out;
  }

  void save(H5Group& g) const override {
    if (model_.label.empty()) throw Error(std::string(kOwner) + ": save before fit");
    g.write("weights", model_.w, {model_.label.size(), dim_ + 1});
    g.write("class_index", model_.label);
    g.attr("solver", o_.solver->name);
    g.attr("C", C_);
    g.attr("bias", o_.bias);
    g.attr("eps", o_.effectiveEps());
    g.attr("dim", static_cast<std::int64_t>(dim_));
    g.attr("n_classes", static_cast<std::int64_t>(n_classes_));
  }

  void load(const H5Group& g) override {
    const std::string solver = g.attrString("solver");
    if (solver != o_.solver->name)
      g.fail("solver", "'" + solver + "' does not match the classifier parameter solver '" + o_.solver->name + "'");
    if (g.attrDouble("bias") != o_.bias) g.fail("bias", "does not match the classifier parameter bias");
    C_ = g.attrDouble("C");
    if (!(C_ > 0.0) || !std::isfinite(C_)) g.fail("C", "is not a positive number");
    const auto dim = g.attrInt("dim"), n_classes = g.attrInt("n_classes");
    if (dim < 1 || dim >= std::numeric_limits<int>::max()) g.fail("dim", "is not in [1, 2^31 - 1)");
    if (n_classes < 2 || n_classes > std::numeric_limits<int>::max()) g.fail("n_classes", "is below 2");
    dim_ = static_cast<std::size_t>(dim);
    n_classes_ = static_cast<int>(n_classes);
    Weights m;
    g.read("class_index", m.label);
    if (m.label.size() < 2 || m.label.size() > static_cast<std::size_t>(n_classes_))
      g.fail("class_index", "length is not in [2, n_classes]");
    std::vector<std::uint8_t> seen(static_cast<std::size_t>(n_classes_), 0);
    for (auto l : m.label) {
      if (l < 0 || l >= n_classes_) g.fail("class_index", "a label outside [0, n_classes)");
      if (seen[l]++) g.fail("class_index", "a label repeated");
    }
    std::vector<hsize_t> dims;
    g.read("weights", m.w, &dims);
    if (dims.size() != 2 || dims[0] != m.label.size() || dims[1] != dim_ + 1)
      g.fail("weights", "shape is not [n_labels, dim + 1]");
    for (float v : m.w)
      if (!std::isfinite(v)) g.fail("weights", "a value is not finite");
    model_ = std::move(m);
  }

  Json fitInfo() const override { return info_; }
  Json tunedParams() const override { return {{"C", C_}, {"cv_folds", 0}}; }

 private:
  static void checkValues(const Matrix& x) {
    for (std::size_t i = 0; i < x.data.size(); ++i)
      if (!std::isfinite(x.data[i]))
        throw Error(std::string(kOwner) + ": row " + std::to_string(i / std::max<std::size_t>(x.cols, 1)) +
                    " has a non-finite value");
  }

  static void checkTrainingData(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes) {
    if (x.rows == 0) throw Error(std::string(kOwner) + ": no training rows");
    if (x.rows != y.size())
      throw Error(std::string(kOwner) + ": " + std::to_string(x.rows) + " rows but " + std::to_string(y.size()) +
                  " labels");
    if (x.rows > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw Error(std::string(kOwner) + ": too many training rows for liblinear");
    if (x.cols == 0 || x.cols + 1 >= static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw Error(std::string(kOwner) + ": rows of dimension " + std::to_string(x.cols) +
                  " (liblinear takes 1 to 2^31 - 2)");
    std::vector<int> seen(static_cast<std::size_t>(std::max(n_classes, 0)), 0);
    for (std::size_t i = 0; i < y.size(); ++i) {
      if (y[i] < 0 || y[i] >= n_classes)
        throw Error(std::string(kOwner) + ": row " + std::to_string(i) + " has label " + std::to_string(y[i]) +
                    " outside [0, " + std::to_string(n_classes) + ")");
      seen[static_cast<std::size_t>(y[i])] = 1;
    }
    int present = 0;
    for (int s : seen) present += s;
    if (present < 2) throw DataGap(kOwner, "the training rows hold only one class; need at least 2");
    checkValues(x);
  }

  /// liblinear on rows `subset` of `rows` (at least two classes among them).
  Weights train(SparseRows& rows, const std::vector<std::size_t>& subset, const std::vector<std::int32_t>& y,
                int n_classes, double C) {
    std::vector<feature_node*> xs;
    std::vector<double> labels;
    std::vector<int> count(static_cast<std::size_t>(n_classes), 0);
    xs.reserve(subset.size());
    labels.reserve(subset.size());
    for (auto i : subset) {
      xs.push_back(rows.row(i));
      labels.push_back(static_cast<double>(y[i]));
      ++count[static_cast<std::size_t>(y[i])];
    }
    std::vector<int> weight_label;
    std::vector<double> weight;
    if (o_.balanced) balancedClassWeights(count, subset.size(), weight_label, weight);
    problem prob{};
    prob.l = static_cast<int>(subset.size());
    prob.n = static_cast<int>(dim_) + (o_.bias > 0.0 ? 1 : 0);
    prob.y = labels.data();
    prob.x = xs.data();
    prob.bias = o_.bias > 0.0 ? o_.bias : -1.0;
    parameter p{};
    p.solver_type = o_.solver->type;
    p.eps = o_.effectiveEps();
    p.C = C;
    p.nr_weight = static_cast<int>(weight.size());
    p.weight_label = weight_label.empty() ? nullptr : weight_label.data();
    p.weight = weight.empty() ? nullptr : weight.data();
    p.p = 0.1;
    p.init_sol = nullptr;
    if (const char* err = check_parameter(&prob, &p)) throw Error(std::string(kOwner) + ": liblinear: " + err);

    std::unique_ptr<::model, ModelDeleter> m;
    {
      std::lock_guard<std::mutex> lock(liblinearMutex());
      liblinearMessages().clear();
      set_print_string_function(&captureMessage);
      std::srand(static_cast<unsigned>(o_.seed));
      m.reset(::train(&prob, &p));
      keepWarnings(liblinearMessages());
    }
    if (!m) throw Error(std::string(kOwner) + ": liblinear's train returned no model");
    Weights out;
    const int nr = get_nr_class(m.get());
    out.label.resize(static_cast<std::size_t>(nr));
    get_labels(m.get(), out.label.data());
    out.w.assign(static_cast<std::size_t>(nr) * (dim_ + 1), 0.0f);
    for (int j = 0; j < nr; ++j) {
      float* w = out.w.data() + static_cast<std::size_t>(j) * (dim_ + 1);
      for (std::size_t d = 0; d < dim_; ++d)
        w[d] = static_cast<float>(get_decfun_coef(m.get(), static_cast<int>(d + 1), j));
      w[dim_] = o_.bias > 0.0 ? static_cast<float>(get_decfun_bias(m.get(), j)) : 0.0f;
    }
    return out;
  }

  /// liblinear's lines that say WARNING (its progress lines are dropped), each once.
  void keepWarnings(const std::string& text) {
    std::size_t begin = 0;
    while (begin < text.size()) {
      std::size_t end = text.find('\n', begin);
      if (end == std::string::npos) end = text.size();
      const std::string line = text.substr(begin, end - begin);
      if (line.find("WARNING") != std::string::npos && messages_.find(line) == std::string::npos)
        messages_ += (messages_.empty() ? "" : "\n") + line;
      begin = end + 1;
    }
  }

  Options o_;
  int n_classes_ = 0;
  std::size_t dim_ = 0;
  double C_ = 0.0;
  Weights model_;
  std::string messages_;
  Json info_ = Json::object();
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Classifier,
                {"linear",
                 "liblinear linear classifier (default: L2-regularized squared-hinge SVC, dual, one-vs-rest, "
                 "bias term on) for signed or wide encodings (vlad, fisher); decision values w_c.x + b_c; C by "
                 "k-fold CV over a grid, folds = contiguous blocks of the training rows (frame order) or "
                 "stratified random (cv_split) (ties: smaller C)",
                 {{"solver", "l2r_l2loss_svc_dual",
                   "l2r_l2loss_svc_dual (liblinear -s 1, sklearn LinearSVC) | l2r_l2loss_svc (-s 2, primal) | "
                   "l2r_l1loss_svc_dual (-s 3, hinge) | mcsvm_cs (-s 4, Crammer-Singer) | l2r_lr (-s 0, logistic) | "
                   "l2r_lr_dual (-s 7) | l1r_l2loss_svc (-s 5, sparse w) | l1r_lr (-s 6); all but mcsvm_cs "
                   "one-vs-rest"},
                  {"C", 1.0, "soft-margin C, used when cv_folds=0"},
                  {"cv_folds", 5, "folds of the search for C on the training set; 0 = no search"},
                  {"cv_split", "blocks",
                   "folds of the search: blocks (contiguous runs of frames, as neighbouring frames are near "
                   "duplicates) | random (stratified, seeded)"},
                  {"c_grid", "0.1,1,10,100,1000", "comma-separated C values searched (svm's grid)"},
                  {"class_weight", "none", "none | balanced (C of class c's rows = C * n / (n_present_classes * n_c))"},
                  {"bias", 1.0, "value of the constant feature appended to every row (liblinear -B); 0 = no bias term"},
                  {"eps", 0.0,
                   "liblinear stopping tolerance (-e, meaning per solver); 0 = liblinear's default for the solver "
                   "(0.1 dual, 0.01 primal)"},
                  {"seed", 1,
                   "srand() seed of liblinear's coordinate descent before every fit, and of the CV folds "
                   "(cv_split=random); train/validate --seed sets it"}},
                 [](const semloc::Params& p) -> std::unique_ptr<semloc::Classifier> {
                   return std::make_unique<semloc::Linear>(p);
                 }});
