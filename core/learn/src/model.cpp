#include "semloc/model.hpp"

#include <algorithm>
#include <cmath>

#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/registry.hpp"

namespace semloc {

void writeModel(const std::string& path, const ModelInfo& m, const Classifier& c) {
  if (m.train_labels.size() != m.train_ids.size())
    fail(path, "model: " + std::to_string(m.train_labels.size()) + " training labels but " +
                   std::to_string(m.train_ids.size()) + " ids");
  if (m.classes.code.size() != m.classes.name.size()) fail(path, "model: class codes and names differ in length");
  H5Writer w(path);
  auto& root = w.root();
  writeProvenance(root, schema::kModel, m.prov);
  root.attr("classifier", m.classifier);
  root.attr("classifier_params", m.classifier_params.dump());
  root.attr("fit_info", m.fit_info.dump());
  root.attr("dim", static_cast<std::int64_t>(m.dim));
  root.attr("encoding", m.encoding);
  root.attr("feature", m.feature);
  root.attr("detector", m.detector);
  root.attr("codebook", m.codebook);
  if (!m.recipe.empty()) root.attr("recipe", m.recipe);
  auto cl = root.group(schema::kClasses);
  cl.write("code", m.classes.code);
  cl.write("name", m.classes.name);
  auto tr = root.group("train");
  tr.write("labels", m.train_labels);
  tr.write("ids", m.train_ids);
  tr.attr("sequence", m.sequence);
  auto g = root.group("model");
  c.save(g);
  if (m.calibration) {
    const auto& cal = *m.calibration;
    auto k = root.group("calibration");
    k.attr("raw_kind", cal.raw_kind);
    k.attr("temperature", cal.fit.temperature);
    k.attr("fitted", static_cast<std::int64_t>(cal.fit.fitted));
    k.attr("fit_rows", static_cast<std::int64_t>(cal.fit.rows));
    k.attr("nll", cal.fit.nll);
    k.attr("nll_at_1", cal.fit.nll_at_1);
    k.attr("folds", static_cast<std::int64_t>(cal.folds));
    if (cal.folds > 0) {
      k.write("cv_labels", cal.cv.label);
      k.write("cv_scores", cal.cv.scores.data, {cal.cv.scores.rows, cal.cv.scores.cols});
      k.write("cv_fold", cal.cv_fold);
    }
  }
  w.commit();
}

Model readModel(const std::string& path) {
  H5Reader r(path);
  const auto& root = r.root();
  Model out;
  auto& m = out.info;
  m.prov = readProvenance(root, schema::kModel);
  m.classifier = root.attrString("classifier");
  try {
    m.classifier_params = root.attrJson("classifier_params");
    m.fit_info = root.attrJson("fit_info");
  } catch (const Json::exception& e) {
    fail(path, std::string("bad JSON in classifier_params/fit_info: ") + e.what());
  }
  const auto dim = root.attrInt("dim");
  if (dim <= 0) fail(path, "dim " + std::to_string(dim) + " is not positive");
  m.dim = static_cast<std::uint32_t>(dim);
  m.encoding = root.attrString("encoding");
  m.feature = root.attrString("feature");
  m.detector = root.attrString("detector");
  m.codebook = root.hasAttr("codebook") ? root.attrString("codebook") : "";
  m.recipe = root.hasAttr("recipe") ? root.attrString("recipe") : "";
  auto cl = root.openGroup(schema::kClasses);
  cl.read("code", m.classes.code);
  cl.read("name", m.classes.name);
  if (m.classes.code.size() != m.classes.name.size()) cl.fail("", "code and name differ in length");
  auto tr = root.openGroup("train");
  tr.read("labels", m.train_labels);
  tr.read("ids", m.train_ids);
  m.sequence = tr.attrString("sequence");
  if (m.train_labels.size() != m.train_ids.size()) tr.fail("ids", "length differs from labels");
  for (auto l : m.train_labels)
    if (l < 0 || l >= static_cast<int>(m.classes.size())) tr.fail("labels", "label outside the class list");

  if (root.has("calibration")) {
    auto k = root.openGroup("calibration");
    Calibration cal;
    cal.raw_kind = k.attrString("raw_kind");
    cal.fit.temperature = k.attrDouble("temperature");
    if (!(cal.fit.temperature > 0) || !std::isfinite(cal.fit.temperature))
      k.fail("", "temperature " + std::to_string(cal.fit.temperature) + " is not a positive number");
    cal.fit.fitted = k.attrInt("fitted") != 0;
    cal.fit.rows = static_cast<std::size_t>(std::max<std::int64_t>(0, k.attrInt("fit_rows")));
    cal.fit.nll = k.attrDouble("nll");
    cal.fit.nll_at_1 = k.attrDouble("nll_at_1");
    const auto folds = k.attrInt("folds");
    const std::size_t n = m.train_labels.size(), C = m.classes.size();
    if (folds < 0 || (folds > 0 && (folds < 2 || static_cast<std::size_t>(folds) > n)))
      k.fail("", "folds " + std::to_string(folds) + " is not 0 or in [2, " + std::to_string(n) + "]");
    cal.folds = static_cast<int>(folds);
    if (cal.folds > 0) {
      k.read("cv_labels", cal.cv.label);
      std::vector<hsize_t> dims;
      k.read("cv_scores", cal.cv.scores.data, &dims);
      k.read("cv_fold", cal.cv_fold);
      if (cal.cv.label.size() != n) k.fail("cv_labels", "length differs from the training labels");
      if (dims.size() != 2 || dims[0] != n || dims[1] != C) k.fail("cv_scores", "shape is not [frames, classes]");
      if (cal.cv_fold.size() != n) k.fail("cv_fold", "length differs from the training labels");
      for (auto l : cal.cv.label)
        if (l < 0 || static_cast<std::size_t>(l) >= C) k.fail("cv_labels", "label outside the class list");
      for (auto f : cal.cv_fold)
        if (f < 0 || f >= cal.folds) k.fail("cv_fold", "block outside [0, folds)");
      for (float v : cal.cv.scores.data)
        if (!(v >= 0.0f && v <= 1.0f)) k.fail("cv_scores", "a score outside [0, 1]");
      cal.cv.scores.rows = n;
      cal.cv.scores.cols = C;
      cal.cv.score_kind = kCalibratedKind;
    }
    m.calibration = std::move(cal);
  }

  if (!ClassifierRegistry::instance().has(m.classifier))
    fail(path, "classifier '" + m.classifier + "' is not known to this semloc");
  const auto& info = ClassifierRegistry::instance().get(m.classifier);
  if (!m.classifier_params.is_object()) fail(path, "classifier_params is not a JSON object");
  for (const auto& spec : info.params)
    if (!m.classifier_params.contains(spec.name))
      fail(path, "classifier_params lacks parameter '" + spec.name + "' of classifier " + m.classifier);
  try {
    out.classifier = info.make(Params(m.classifier_params));
    out.classifier->load(root.openGroup("model"));
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(path, 0) == 0) throw;
    fail(path, what);
  }
  return out;
}

Params resolveClassifierParams(const std::string& classifier, const std::vector<std::string>& overrides,
                               std::optional<std::uint64_t> seed) {
  const auto& info = ClassifierRegistry::instance().get(classifier);
  std::vector<std::string> all = overrides;
  if (seed) {
    bool declares = false;
    for (const auto& s : info.params) declares = declares || s.name == "seed";
    if (declares) {
      for (const auto& o : overrides)
        if (o.rfind("seed=", 0) == 0)
          throw Error("--seed and --param seed=... both given for classifier " + classifier);
      all.push_back("seed=" + std::to_string(*seed));
    }
  }
  return resolveParams(info.params, all, "classifier " + classifier);
}

void requireLabels(const HistogramSet& h, const std::string& path) {
  std::size_t unlabeled = 0;
  std::string first;
  for (std::size_t i = 0; i < h.frames.size(); ++i)
    if (h.frames.label[i] < 0 && unlabeled++ == 0) first = h.frames.id[i];
  if (unlabeled)
    fail(path, std::to_string(unlabeled) + " of " + std::to_string(h.frames.size()) +
                   " frames are unlabeled (first: '" + first + "'); training needs every frame labelled");
}

Model trainModel(const HistogramSet& h, const std::string& path, const std::string& classifier,
                 const Params& params, const Provenance& prov, int calibration_folds) {
  requireLabels(h, path);
  if (h.frames.size() == 0) fail(path, "no frames to train on");
  Model out;
  out.classifier = ClassifierRegistry::instance().get(classifier).make(params);
  try {
    out.classifier->fit(h.histograms, h.frames.label, static_cast<int>(h.classes.size()));
  } catch (const Error& e) {
    fail(path, e.what());
  }
  auto& m = out.info;
  m.prov = prov;
  m.classifier = classifier;
  m.classifier_params = params.json();
  m.fit_info = out.classifier->fitInfo();
  m.dim = static_cast<std::uint32_t>(h.histograms.cols);
  m.encoding = h.encoding;
  m.codebook = h.codebook;
  m.recipe = h.recipe;
  m.feature = h.feature;
  m.detector = h.detector;
  m.sequence = h.sequence;
  m.classes = h.classes;
  m.train_labels = h.frames.label;
  m.train_ids = h.frames.id;
  if (calibration_folds >= 2) {
    Json tuned = params.json();
    const Json chosen = out.classifier->tunedParams();
    for (const auto& [key, value] : chosen.items()) tuned[key] = value;
    try {
      m.calibration = fitCalibration(h.histograms, h.frames.label, static_cast<int>(h.classes.size()), classifier,
                                     Params(tuned), calibration_folds);
    } catch (const Error& e) {
      fail(path, std::string("calibration: ") + e.what());
    }
  }
  return out;
}

std::vector<std::uint8_t> trainedClasses(const ModelInfo& info) {
  std::vector<std::uint8_t> present(info.classes.size(), 0);
  for (auto l : info.train_labels)
    if (l >= 0 && static_cast<std::size_t>(l) < present.size()) present[static_cast<std::size_t>(l)] = 1;
  return present;
}

PredictionSet predictCalibrated(const Model& m, const Matrix& x) {
  PredictionSet p = m.classifier->predict(x);
  if (!m.info.calibration) return p;
  return calibrateSet(p, m.info.calibration->fit.temperature, trainedClasses(m.info));
}

void checkHistogramsAgainstModel(const Model& model, const std::string& model_path, const HistogramSet& h,
                                 const std::string& hist_path) {
  const auto& m = model.info;
  const std::string both = " (model " + model_path + ", histograms " + hist_path + ")";
  if (h.histograms.cols != m.dim)
    fail(hist_path, "histograms have dimension " + std::to_string(h.histograms.cols) + " but the model " +
                        model_path + " was trained on dimension " + std::to_string(m.dim));
  if (h.classes.code != m.classes.code)
    fail(hist_path, "class list differs from the model's" + both);
  if (h.encoding != m.encoding || h.feature != m.feature || h.detector != m.detector)
    fail(hist_path, "histograms are " + h.encoding + "/" + h.feature + "/" + h.detector +
                        " but the model was trained on " + m.encoding + "/" + m.feature + "/" + m.detector + both);
  // the same K is not the same dictionary: the words must be the model's
  if (!h.codebook.empty() && !m.codebook.empty() && h.codebook != m.codebook)
    fail(hist_path, "histograms were encoded with dictionary " + h.codebook +
                        " but the model was trained on histograms of dictionary " + m.codebook +
                        " (same feature and K, other words)" + both);
  // global descriptors made another way (say another ESF parameter) are other features
  if (!h.recipe.empty() && !m.recipe.empty() && h.recipe != m.recipe)
    fail(hist_path, "frames were described differently (" + h.recipe + ") from the model's training frames (" +
                        m.recipe + ")" + both);
}

}  // namespace semloc
