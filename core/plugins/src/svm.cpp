// svm: libsvm C-SVC (one-vs-one) on a precomputed histogram kernel, parameter kernel:
//   chi2 (default): K(x, y) = exp(-gamma * chi2(x, y)),  chi2 = sum_i (x_i - y_i)^2 / (x_i + y_i)  (0/0 terms = 0)
//     gamma = gamma_scale / mean chi2 over all training pairs i < j (label-free; 1/mean := 1 if mean = 0)
//   intersection: K(x, y) = sum_i min(x_i, y_i) (Swain & Ballard 1991; Maji, Berg & Malik, CVPR 2008).
//     No gamma: gamma_scale and gamma_scale_grid are unused, the search is over c_grid alone.
// Both need rows >= 0 (histograms); a negative or non-finite value is refused naming the kernel.
//
// C and gamma_scale: with cv_folds >= 2, every (C, gamma_scale) of c_grid x
// gamma_scale_grid is scored by cv_folds-fold cross-validation on the training
// set, by plain accuracy of the held-out predictions (all n rows pooled). The
// folds are makeFolds(y, n, cv_folds, cv_split, seed) (validation.hpp):
//   cv_split=blocks (default): cv_folds contiguous blocks of the training rows
//     in their given order, fold of row i = floor(i * cv_folds / n_rows); seed
//     unused. The rows are frames of a walk, neighbours near duplicates, so
//     random folds leak (CV accuracy ~1 whatever C and gamma); blocks do not.
//   cv_split=random: stratifiedFolds(y, n, cv_folds, seed), as before blocks.
// A fold's training part may then lack classes (never predicted in that fold;
// its held-out rows of them count as errors); a training part of a single
// class predicts that class. The best wins; ties go to the smaller
// C, then to the gamma_scale nearest 1 (|log gamma_scale|), then the smaller
// gamma_scale. cv_folds = 0 uses the given C and gamma_scale. The mean chi2 is
// computed once from all training rows, so every fold shares one kernel.
// fit_info "cv": {folds, split, seed, metric, grid: [{C, gamma_scale, gamma,
// accuracy}]} (intersection: [{C, accuracy}]), and "cv_accuracy" (the best);
// fit_info "kernel" only for intersection.
//
// Saved in /model: libsvm_model (string: libsvm's own model text, the SVs
// renumbered 1..n_sv), support_vectors float32[n_sv, dim] (the training rows
// the SVs are, in libsvm's SV order), sv_train_index int64[n_sv] (their row in
// the training set), class_index int32[n_labels] (libsvm's label order; the
// labels are indices into /classes); attributes gamma, gamma_scale, C,
// mean_chi2, dim, n_classes, probability. intersection: attribute kernel =
// "intersection" and no gamma, gamma_scale, mean_chi2 (a chi2 model has no
// kernel attribute, so its file is as before the kernel parameter existed).
//
// scores: "decision" (per class c, the mean over the other classes j of the
// one-vs-one decision value of the pair (c, j), signed towards c; classes the
// model never saw get 0; the label is libsvm's one-vs-one vote winner) or,
// with probability=true, "probability" (libsvm's pairwise-coupling estimates;
// libsvm's internal 5-fold CV for them uses rand(), seeded with srand(seed)
// before training: random folds, so on a walk they come out over-confident).
// train turns either into calibrated probabilities (calibration.hpp).
#include <libsvm/svm.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/kernels.hpp"
#include "semloc/plugins.hpp"
#include "semloc/registry.hpp"
#include "semloc/parallel.hpp"
#include "semloc/validation.hpp"

namespace semloc {
namespace {

void silentPrint(const char*) {}

struct ModelDeleter {
  void operator()(svm_model* m) const { svm_free_and_destroy_model(&m); }
};
using ModelPtr = std::unique_ptr<svm_model, ModelDeleter>;

/// A file in the temp folder, removed on destruction.
// libsvm saves and loads models by file name only: an anonymous in-memory
// file, named through /proc, never touches a disk (nor a full /tmp).
class TempFile {
 public:
  TempFile() {
    fd_ = ::memfd_create("semloc-svm-model", 0);
    if (fd_ < 0) throw Error("classifier svm: cannot create an in-memory file for libsvm's model");
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~TempFile() { ::close(fd_); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in && !in.eof()) throw Error(path + ": cannot read libsvm model");
  return s.str();
}

/// Kernel rows in libsvm's precomputed layout: row i is
/// {0: i+1} {1: K(i,0)} ... {cols: K(i,cols-1)} {-1}, K(i, k) = value(m[i * cols + k]).
class KernelRows {
 public:
  template <class Value>
  KernelRows(const std::vector<double>& m, std::size_t rows, std::size_t cols, Value value)
      : rows_(rows), width_(cols + 2), nodes_(rows * width_) {
    parallelFor(rows, [&](std::size_t i) {
      svm_node* r = nodes_.data() + i * width_;
      r[0].index = 0;
      r[0].value = static_cast<double>(i + 1);
      const double* d = m.data() + i * cols;
      for (std::size_t k = 0; k < cols; ++k) {
        r[k + 1].index = static_cast<int>(k + 1);
        r[k + 1].value = value(d[k]);
      }
      r[cols + 1].index = -1;
      r[cols + 1].value = 0.0;
    });
  }
  svm_node* row(std::size_t i) { return nodes_.data() + i * width_; }

 private:
  std::size_t rows_, width_;
  std::vector<svm_node> nodes_;
};

/// exp(-gamma * chi2) of a chi2 distance.
struct ExpChi2 {
  double gamma;
  double operator()(double chi2) const { return expChi2FromDistance(chi2, gamma); }
};
/// A kernel value taken as it is (intersection).
struct AsIs {
  double operator()(double v) const { return v; }
};

struct Options {
  HistogramKernel kernel = HistogramKernel::Chi2;
  double C = 10.0, gamma_scale = 1.0, eps = 1e-3;
  int cv_folds = 5;
  std::string cv_split = "blocks";
  std::vector<double> c_grid, gamma_grid;
  bool balanced = false, probability = false;
  std::uint64_t seed = 1;
};

/// Train on rows `subset` of `k` (all of them if empty). The model points into k.
ModelPtr train(KernelRows& k, const std::vector<std::size_t>& subset, const std::vector<std::int32_t>& y,
               int n_classes, double C, const Options& o, bool probability) {
  std::vector<svm_node*> x;
  std::vector<double> labels;
  x.reserve(subset.size());
  labels.reserve(subset.size());
  std::vector<int> count(static_cast<std::size_t>(n_classes), 0);
  for (auto i : subset) {
    x.push_back(k.row(i));
    labels.push_back(static_cast<double>(y[i]));
    ++count[static_cast<std::size_t>(y[i])];
  }
  std::vector<int> weight_label;
  std::vector<double> weight;
  if (o.balanced) balancedClassWeights(count, subset.size(), weight_label, weight);
  svm_problem prob;
  prob.l = static_cast<int>(subset.size());
  prob.y = labels.data();
  prob.x = x.data();
  svm_parameter p{};
  p.svm_type = C_SVC;
  p.kernel_type = PRECOMPUTED;
  p.degree = 3;
  p.gamma = 0.0;
  p.coef0 = 0.0;
  p.cache_size = 100;
  p.eps = o.eps;
  p.C = C;
  p.nr_weight = static_cast<int>(weight.size());
  p.weight_label = weight_label.empty() ? nullptr : weight_label.data();
  p.weight = weight.empty() ? nullptr : weight.data();
  p.nu = 0.5;
  p.p = 0.1;
  p.shrinking = 1;
  p.probability = probability ? 1 : 0;
  if (const char* err = svm_check_parameter(&prob, &p)) throw Error(std::string("classifier svm: libsvm: ") + err);
  // svm_train copies what it keeps (labels, weights) and points only into the node rows.
  return ModelPtr(svm_train(&prob, &p));
}

class Svm final : public Classifier {
 public:
  explicit Svm(const Params& params) {
    svm_set_print_string_function(&silentPrint);
    o_.kernel = parseHistogramKernel(params.str("kernel"), "classifier svm");
    o_.C = params.num("C");
    o_.gamma_scale = params.num("gamma_scale");
    o_.eps = params.num("eps");
    o_.cv_folds = static_cast<int>(params.integer("cv_folds"));
    o_.cv_split = params.str("cv_split");
    checkFoldSplit(o_.cv_split, "classifier svm: cv_split");
    o_.c_grid = parseGrid(params.str("c_grid"), "classifier svm", "c_grid");
    o_.gamma_grid = parseGrid(params.str("gamma_scale_grid"), "classifier svm", "gamma_scale_grid");
    const auto cw = params.str("class_weight");
    if (cw != "none" && cw != "balanced")
      throw Error("classifier svm: class_weight '" + cw + "' is not one of none, balanced");
    o_.balanced = cw == "balanced";
    o_.probability = params.flag("probability");
    o_.seed = static_cast<std::uint64_t>(params.integer("seed"));
    if (!(o_.C > 0.0) || !std::isfinite(o_.C)) throw Error("classifier svm: C must be > 0");
    if (!(o_.gamma_scale > 0.0) || !std::isfinite(o_.gamma_scale))
      throw Error("classifier svm: gamma_scale must be > 0");
    if (!(o_.eps > 0.0)) throw Error("classifier svm: eps must be > 0");
    if (o_.cv_folds < 0 || o_.cv_folds == 1)
      throw Error("classifier svm: cv_folds must be 0 (no search) or >= 2, got " + std::to_string(o_.cv_folds));
  }

  void fit(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes) override {
    checkTrainingData(x, y, n_classes);
    checkValues(x);
    const std::size_t n = x.rows;
    n_classes_ = n_classes;
    dim_ = x.cols;
    if (o_.kernel == HistogramKernel::Intersection) {
      fitIntersection(x, y, n_classes);
      return;
    }
    const auto dist = selfDistances(x, Distance::Chi2);
    mean_chi2_ = meanPairDistance(dist, n);
    const double inv_mean = mean_chi2_ > 0.0 ? 1.0 / mean_chi2_ : 1.0;

    info_ = Json::object();
    double C = o_.C, gscale = o_.gamma_scale;
    if (o_.cv_folds >= 2) {
      const auto fold = makeFolds(y, n_classes, o_.cv_folds, o_.cv_split, o_.seed);
      Json grid = Json::array();
      double best_acc = -1.0;
      for (double g : o_.gamma_grid) {
        KernelRows k(dist, n, n, ExpChi2{g * inv_mean});
        const auto acc = searchC(k, fold, y, n_classes);
        for (std::size_t ci = 0; ci < o_.c_grid.size(); ++ci) {
          grid.push_back(
              {{"C", o_.c_grid[ci]}, {"gamma_scale", g}, {"gamma", g * inv_mean}, {"accuracy", acc[ci]}});
          if (better(acc[ci], o_.c_grid[ci], g, best_acc, C, gscale) || best_acc < 0.0) {
            best_acc = acc[ci];
            C = o_.c_grid[ci];
            gscale = g;
          }
        }
      }
      recordCv(grid, best_acc);
    }
    C_ = C;
    gamma_scale_ = gscale;
    gamma_ = gscale * inv_mean;

    {
      KernelRows k(dist, n, n, ExpChi2{gamma_});
      fitFinal(k, x, y, n_classes);
    }

    info_["C"] = C_;
    info_["gamma_scale"] = gamma_scale_;
    info_["gamma"] = gamma_;
    info_["mean_chi2"] = mean_chi2_;
    recordSupportVectors();
  }

  PredictionSet predict(const Matrix& x) const override {
    if (!model_) throw Error("classifier svm: predict before fit/load");
    if (x.cols != dim_)
      throw Error("classifier svm: rows of dimension " + std::to_string(x.cols) + ", the model has dimension " +
                  std::to_string(dim_));
    checkValues(x);
    const std::size_t l = sv_.rows, nr = static_cast<std::size_t>(model_->nr_class);
    PredictionSet out;
    out.label.assign(x.rows, -1);
    out.scores.rows = x.rows;
    out.scores.cols = static_cast<std::size_t>(n_classes_);
    out.scores.data.assign(out.scores.rows * out.scores.cols, 0.0f);
    out.score_kind = o_.probability ? "probability" : "decision";
    parallelFor(x.rows, [&](std::size_t r) {
      std::vector<svm_node> node(l + 2);
      node[0].index = 0;
      node[0].value = 0.0;
      const float* xr = x.row(r);
      for (std::size_t s = 0; s < l; ++s) {
        node[s + 1].index = static_cast<int>(s + 1);
        node[s + 1].value = o_.kernel == HistogramKernel::Chi2
                                ? expChi2FromDistance(chi2Distance(xr, sv_.row(s), dim_), gamma_)
                                : intersectionKernel(xr, sv_.row(s), dim_);
      }
      node[l + 1].index = -1;
      node[l + 1].value = 0.0;
      float* sc = out.scores.row(r);
      double label;
      if (o_.probability) {
        std::vector<double> prob(nr);
        label = svm_predict_probability(model_.get(), node.data(), prob.data());
        for (std::size_t c = 0; c < nr; ++c) sc[model_->label[c]] = static_cast<float>(prob[c]);
      } else {
        // per class: the mean of its one-vs-one decision values, oriented
        // towards it (libsvm's label is still the vote winner)
        std::vector<double> dec(nr * (nr - 1) / 2 + 1), sum(nr, 0.0);
        label = svm_predict_values(model_.get(), node.data(), dec.data());
        std::size_t p = 0;
        for (std::size_t i = 0; i < nr; ++i)
          for (std::size_t j = i + 1; j < nr; ++j, ++p) {
            sum[i] += dec[p];
            sum[j] -= dec[p];
          }
        for (std::size_t c = 0; c < nr; ++c)
          sc[model_->label[c]] = static_cast<float>(nr > 1 ? sum[c] / static_cast<double>(nr - 1) : 0.0);
      }
      out.label[r] = static_cast<std::int32_t>(label);
    });
    return out;
  }

  void save(H5Group& g) const override {
    if (!model_) throw Error("classifier svm: save before fit");
    g.writeString("libsvm_model", text_);
    g.write("support_vectors", sv_.data, {sv_.rows, sv_.cols});
    g.write("sv_train_index", sv_index_);
    std::vector<std::int32_t> labels(model_->label, model_->label + model_->nr_class);
    g.write("class_index", labels);
    if (o_.kernel == HistogramKernel::Chi2) {
      g.attr("gamma", gamma_);
      g.attr("gamma_scale", gamma_scale_);
    } else {
      g.attr("kernel", histogramKernelName(o_.kernel));
    }
    g.attr("C", C_);
    if (o_.kernel == HistogramKernel::Chi2) g.attr("mean_chi2", mean_chi2_);
    g.attr("dim", static_cast<std::int64_t>(dim_));
    g.attr("n_classes", static_cast<std::int64_t>(n_classes_));
    g.attr("probability", static_cast<std::int64_t>(o_.probability));
  }

  void load(const H5Group& g) override {
    // a chi2 model has no kernel attribute (its file is as before the parameter existed)
    const std::string kernel = g.hasAttr("kernel") ? g.attrString("kernel") : std::string("chi2");
    if (kernel != histogramKernelName(o_.kernel))
      g.fail("kernel", "'" + kernel + "' does not match the classifier parameter kernel '" +
                           histogramKernelName(o_.kernel) + "'");
    if (o_.kernel == HistogramKernel::Chi2) {
      gamma_ = g.attrDouble("gamma");
      gamma_scale_ = g.attrDouble("gamma_scale");
      mean_chi2_ = g.attrDouble("mean_chi2");
    }
    C_ = g.attrDouble("C");
    dim_ = static_cast<std::size_t>(g.attrInt("dim"));
    n_classes_ = static_cast<int>(g.attrInt("n_classes"));
    if ((g.attrInt("probability") != 0) != o_.probability)
      g.fail("probability", "does not match the classifier parameter probability");
    std::vector<float> sv;
    std::vector<hsize_t> dims;
    g.read("support_vectors", sv, &dims);
    if (dims.size() != 2 || dims[1] != dim_) g.fail("support_vectors", "shape is not [n_sv, dim]");
    std::vector<std::int64_t> sv_index;
    g.read("sv_train_index", sv_index);
    if (sv_index.size() != dims[0]) g.fail("sv_train_index", "length differs from support_vectors");
    Matrix m;
    m.rows = dims[0];
    m.cols = dims[1];
    m.data = std::move(sv);
    try {
      adopt(g.readString("libsvm_model"), std::move(m), sv_index);
    } catch (const Error& e) {
      g.fail("libsvm_model", e.what());
    }
    for (int c = 0; c < model_->nr_class; ++c)
      if (model_->label[c] < 0 || model_->label[c] >= n_classes_) g.fail("libsvm_model", "label outside the class list");
  }

  Json fitInfo() const override { return info_; }
  Json tunedParams() const override {
    if (o_.kernel == HistogramKernel::Intersection) return {{"C", C_}, {"cv_folds", 0}};
    return {{"C", C_}, {"gamma_scale", gamma_scale_}, {"cv_folds", 0}};
  }

 private:
  static bool better(double acc, double c, double g, double best_acc, double best_c, double best_g) {
    if (acc != best_acc) return acc > best_acc;
    if (c != best_c) return c < best_c;
    const double lg = std::abs(std::log(g)), lb = std::abs(std::log(best_g));
    if (lg != lb) return lg < lb;
    return g < best_g;
  }

  void checkValues(const Matrix& x) const {
    for (std::size_t i = 0; i < x.data.size(); ++i)
      if (!std::isfinite(x.data[i]) || x.data[i] < 0.0f)
        throw Error("classifier svm: row " + std::to_string(i / std::max<std::size_t>(x.cols, 1)) +
                    " has a negative or non-finite value; the " +
                    (o_.kernel == HistogramKernel::Chi2 ? "chi-square" : "intersection") +
                    " kernel needs histograms >= 0 (signed encodings such as vlad or fisher: classifier linear)");
  }

  /// Held-out accuracy of every C of c_grid on kernel k, folds `fold`.
  std::vector<double> searchC(KernelRows& k, const std::vector<int>& fold, const std::vector<std::int32_t>& y,
                              int n_classes) const {
    const std::size_t n = y.size();
    const std::size_t nc = o_.c_grid.size(), nf = static_cast<std::size_t>(o_.cv_folds);
    std::vector<std::vector<std::int32_t>> pred(nc, std::vector<std::int32_t>(n, -1));
    parallelFor(nc * nf, [&](std::size_t task) {
      const std::size_t ci = task / nf;
      const int f = static_cast<int>(task % nf);
      std::vector<std::size_t> tr, te;
      for (std::size_t i = 0; i < n; ++i) (fold[i] == f ? te : tr).push_back(i);
      bool one_class = true;
      for (auto i : tr) one_class = one_class && y[i] == y[tr.front()];
      if (one_class) {
        for (auto i : te) pred[ci][i] = y[tr.front()];
        return;
      }
      auto m = train(k, tr, y, n_classes, o_.c_grid[ci], o_, false);
      for (auto i : te) pred[ci][i] = static_cast<std::int32_t>(svm_predict(m.get(), k.row(i)));
    });
    std::vector<double> acc(nc);
    for (std::size_t ci = 0; ci < nc; ++ci) {
      std::size_t correct = 0;
      for (std::size_t i = 0; i < n; ++i) correct += pred[ci][i] == y[i];
      acc[ci] = static_cast<double>(correct) / static_cast<double>(n);
    }
    return acc;
  }

  void recordCv(const Json& grid, double best_acc) {
    info_["cv"] = {{"folds", o_.cv_folds},
                   {"split", o_.cv_split},
                   {"seed", o_.seed},
                   {"metric", "accuracy"},
                   {"grid", grid}};
    info_["cv_accuracy"] = best_acc;
  }

  /// The model on all rows, on kernel k (rows of x), adopted with its SV rows.
  void fitFinal(KernelRows& k, const Matrix& x, const std::vector<std::int32_t>& y, int n_classes) {
    const std::size_t n = x.rows;
    std::vector<std::size_t> all(n);
    for (std::size_t i = 0; i < n; ++i) all[i] = i;
    std::string text;
    std::vector<std::int64_t> sv_index;
    {
      if (o_.probability) std::srand(static_cast<unsigned>(o_.seed));
      auto m = train(k, all, y, n_classes, C_, o_, o_.probability);
      // Renumber the SVs 1..l so that prediction needs only the SV rows. The
      // SV node arrays are rows of k, which the caller discards right after.
      for (int s = 0; s < m->l; ++s) {
        sv_index.push_back(static_cast<std::int64_t>(m->sv_indices[s]) - 1);
        m->SV[s][0].value = static_cast<double>(s + 1);
      }
      TempFile tmp;
      if (svm_save_model(tmp.path().c_str(), m.get()) != 0) throw Error("classifier svm: libsvm cannot save its model (out of memory or over the file size limit?)");
      text = readAll(tmp.path());
    }
    std::vector<std::size_t> rows(sv_index.begin(), sv_index.end());
    adopt(text, selectRows(x, rows), sv_index);
  }

  void recordSupportVectors() {
    info_["n_sv"] = model_->l;
    Json per = Json::object();
    for (int c = 0; c < model_->nr_class; ++c) per[std::to_string(model_->label[c])] = model_->nSV[c];
    info_["n_sv_per_class"] = per;
    info_["class_weight"] = o_.balanced ? "balanced" : "none";
  }

  /// kernel=intersection: one kernel matrix, the search over C alone (ties: smaller C).
  void fitIntersection(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes) {
    const std::size_t n = x.rows;
    const auto gram = selfIntersections(x);
    KernelRows k(gram, n, n, AsIs{});
    info_ = Json::object();
    double C = o_.C;
    if (o_.cv_folds >= 2) {
      const auto fold = makeFolds(y, n_classes, o_.cv_folds, o_.cv_split, o_.seed);
      const auto acc = searchC(k, fold, y, n_classes);
      Json grid = Json::array();
      double best_acc = -1.0;
      for (std::size_t ci = 0; ci < o_.c_grid.size(); ++ci) {
        grid.push_back({{"C", o_.c_grid[ci]}, {"accuracy", acc[ci]}});
        if (acc[ci] > best_acc || (acc[ci] == best_acc && o_.c_grid[ci] < C)) {
          best_acc = acc[ci];
          C = o_.c_grid[ci];
        }
      }
      recordCv(grid, best_acc);
    }
    C_ = C;
    gamma_ = gamma_scale_ = mean_chi2_ = 0.0;
    fitFinal(k, x, y, n_classes);
    info_["kernel"] = histogramKernelName(o_.kernel);
    info_["C"] = C_;
    recordSupportVectors();
  }

  static void checkTrainingData(const Matrix& x, const std::vector<std::int32_t>& y, int n_classes) {
    if (x.rows == 0) throw Error("classifier svm: no training rows");
    if (x.rows != y.size())
      throw Error("classifier svm: " + std::to_string(x.rows) + " rows but " + std::to_string(y.size()) + " labels");
    if (x.rows > static_cast<std::size_t>(std::numeric_limits<int>::max() / 2))
      throw Error("classifier svm: too many training rows for libsvm");
    std::vector<int> seen(static_cast<std::size_t>(std::max(n_classes, 0)), 0);
    for (std::size_t i = 0; i < y.size(); ++i) {
      if (y[i] < 0 || y[i] >= n_classes)
        throw Error("classifier svm: row " + std::to_string(i) + " has label " + std::to_string(y[i]) +
                    " outside [0, " + std::to_string(n_classes) + ")");
      seen[static_cast<std::size_t>(y[i])] = 1;
    }
    int present = 0;
    for (int s : seen) present += s;
    if (present < 2) throw DataGap("classifier svm", "the training rows hold only one class; need at least 2");
  }

  /// Take a libsvm model text whose SVs are numbered 1..n_sv and the SV rows.
  void adopt(const std::string& text, Matrix sv, const std::vector<std::int64_t>& sv_index) {
    TempFile tmp;
    {
      std::ofstream out(tmp.path(), std::ios::binary);
      out << text;
      if (!out) throw Error("classifier svm: cannot write libsvm's model to an in-memory file");
    }
    ModelPtr m(svm_load_model(tmp.path().c_str()));
    if (!m) throw Error("libsvm cannot parse the model text");
    if (m->param.svm_type != C_SVC || m->param.kernel_type != PRECOMPUTED)
      throw Error("not a C-SVC model with a precomputed kernel");
    if (static_cast<std::size_t>(m->l) != sv.rows)
      throw Error("libsvm model has " + std::to_string(m->l) + " SVs, " + std::to_string(sv.rows) + " rows stored");
    for (int s = 0; s < m->l; ++s)
      if (m->SV[s][0].index != 0 || m->SV[s][0].value != static_cast<double>(s + 1))
        throw Error("libsvm model SV " + std::to_string(s) + " is not numbered " + std::to_string(s + 1));
    if (o_.probability && svm_check_probability_model(m.get()) == 0)
      throw Error("libsvm model has no probability information");
    model_ = std::move(m);
    text_ = text;
    sv_ = std::move(sv);
    sv_index_ = sv_index;
  }

  Options o_;
  int n_classes_ = 0;
  std::size_t dim_ = 0;
  double C_ = 0.0, gamma_ = 0.0, gamma_scale_ = 0.0, mean_chi2_ = 0.0;
  ModelPtr model_;
  std::string text_;
  Matrix sv_;
  std::vector<std::int64_t> sv_index_;
  Json info_ = Json::object();
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Classifier,
                {"svm",
                 "libsvm C-SVC, one-vs-one, precomputed histogram kernel (kernel): exp(-gamma*chi2), gamma = "
                 "gamma_scale / mean training chi2, or the intersection sum_i min(x_i, y_i); C (and chi2's "
                 "gamma_scale) by k-fold CV over a grid, folds = contiguous blocks of the training rows (frame "
                 "order) or stratified random (cv_split) (ties: smaller C, then gamma_scale nearest 1)",
                 {{"kernel", "chi2",
                   "chi2 (exp(-gamma*chi2)) | intersection (sum_i min(x_i, y_i), no gamma: only C is searched); "
                   "both need histograms >= 0"},
                  {"C", 10.0, "soft-margin C, used when cv_folds=0"},
                  {"gamma_scale", 1.0,
                   "gamma multiplier (gamma = gamma_scale / mean chi2), used when cv_folds=0 (chi2 only)"},
                  {"cv_folds", 5, "folds of the grid search on the training set; 0 = no search"},
                  {"cv_split", "blocks",
                   "folds of the grid search: blocks (contiguous runs of frames, as neighbouring frames are near "
                   "duplicates) | random (stratified, seeded)"},
                  {"c_grid", "0.1,1,10,100,1000", "comma-separated C values searched"},
                  {"gamma_scale_grid", "0.25,0.5,1,2,4", "comma-separated gamma_scale values searched (chi2 only)"},
                  {"class_weight", "none", "none | balanced (C_c = C * n / (n_present_classes * n_c))"},
                  {"probability", false, "libsvm probability estimates as scores (else per-class one-vs-one decision values)"},
                  {"eps", 0.001, "libsvm stopping tolerance (svm-train -e)"},
                  {"seed", 1,
                   "seed of the CV folds (cv_split=random) and of libsvm's probability CV; train/validate --seed "
                   "sets it"}},
                 [](const semloc::Params& p) -> std::unique_ptr<semloc::Classifier> {
                   return std::make_unique<semloc::Svm>(p);
                 }});
