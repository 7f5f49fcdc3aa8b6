// The pipeline's one declaration and what is generated from it: the Make
// fragment that Makefile.pipeline includes, and the JSON the tools read.
#include "semloc/declared.hpp"

#include <algorithm>
#include <map>
#include <set>

#include "semloc/error.hpp"
#include "semloc/plugins.hpp"
#include "semloc/smooth.hpp"

namespace semloc {

namespace {

PipelineDecl declare() {
  PipelineDecl p;
  // ---- stages: every executable of stages/ (CMake builds one per file), in pipeline order
  p.stages = {
      {"detect", "3D keypoints of every frame of a sequence", true, "1G"},
      {"describe", "local descriptors at the keypoints, or one global descriptor per frame", true, "2G"},
      {"merge", "the frame shards of a per-frame artifact joined in frame order", true, "512M"},
      {"cluster", "k-means dictionary of 3D words from the training descriptors", true, "2G"},
      {"encode", "one encoding per frame (Bag-of-Words, soft, VLAD, Fisher; a spatial pyramid)", true, "1G"},
      {"train", "a classifier fitted on the training histograms", true, "4G"},
      {"classify", "the test frames' predictions", true, "1G"},
      {"fuse", "late fusion of several models' calibrated predictions", false, ""},
      {"smooth", "temporal smoothing of the predictions along the walk", true, "512M", true},
      {"score", "report.json, report.md and the confusion matrix", true, "512M", true},
      {"validate", "block cross-validation of a classifier's parameters on one sequence", false, ""},
      {"localize", "the robot side: a trained model on live frames", false, ""},
      {"show", "one frame drawn: a PNG of its keypoints by word and its scores, a PLY of its keypoints", false, ""},
      {"import-features", "descriptors computed elsewhere, as a descriptors artifact", false, ""},
  };
  // ---- dimensions of a run, in the order of its folders
  //            name          var       run key       default  grid var      grid default
  p.dimensions = {
      {"detector", "DET", "detector", "us", "GRID_DETS", "narf harris3d us", "$(v)", "global", "none", "", false,
       "detector"},
      {"feature", "FEAT", "feature", "fpfh", "GRID_FEATS", "narf shot shotcolor pfhrgb fpfh", "$(v)", "$(v)", "",
       "", false, "feature"},
      {"dictionary", "DICT", "k", "50", "GRID_DICTS", "25 50 100 200", "dict-$(TRAIN_SEQ)-k$(v)",
       "fit-$(TRAIN_SEQ)", "0", "", true, ""},
      {"encoding", "ENC", "encoding", "bow", "GRID_ENCS", "bow", "enc-$(v)", "", "global", "bow", false,
       "encoder"},
      {"pyramid", "PYR", "pyramid", "none", "GRID_PYRS", "none", "pyr-$(v)", "", "none", "none", false, ""},
      {"classifier", "CLS", "classifier", "svm", "GRID_CLS", "svm knn", "$(v)", "$(v)", "", "", false,
       "classifier", false, "GRID_CLS_SIGNED", "linear"},
      {"smoothing", "SMOOTH", "smooth", "none", "GRID_SMOOTH", "hmm window", "smooth-$(v)", "smooth-$(v)", "",
       "none", false, "smoothing", true},
  };
  // ---- artifacts: the folder of a dimension, a file name over the sequence $(s)
  p.artifacts = {
      {"keypoints", "detector", "keypoints-$(s).h5", "-", "keypoints"},
      {"descriptors", "feature", "descriptors-$(s).h5", "-", "descriptors"},
      // with a GMM (cluster --gmm) when the encoder needs one: a file of its own beside the k-means one
      {"dictionary", "dictionary", "$(if $(filter $(SEMLOC_GMM_ENCODERS),$(encoding)),gmm,dictionary).h5", "-",
       "dictionary"},
      {"histograms", "pyramid", "histograms-$(s).h5", "feature", "histograms"},
      {"model", "classifier", "model.h5", "classifier", "model"},
      {"predictions", "classifier", "predictions-$(s).h5", "classifier", "predictions"},
      {"smoothed", "smoothing", "predictions-$(s).h5", "smoothing", "predictions"},
      {"report", "smoothing", "report-$(s)", "smoothing", ""},
  };
  // ---- rules: the stage, what it makes, from what, with which options
  auto rule = [](std::string stage, std::string out, std::vector<std::string> in, std::string args) {
    RuleDecl r;
    r.stage = std::move(stage);
    r.output = std::move(out);
    r.inputs = std::move(in);
    r.args = std::move(args);
    return r;
  };
  RuleDecl detect = rule("detect", "keypoints", {"manifest", "clouds"},
                         "--manifest $(DATA) --sequence $(s) --detector $(detector)");
  detect.when = "local", detect.per_sequence = detect.sharded = true;
  detect.stamp = {"detect.opts", "detector", "$(DETECT_OPTS) $(DETECT_OPTS_$(detector))", ""};
  RuleDecl describe = rule("describe", "descriptors", {"keypoints", "clouds"},
                           "--manifest $(DATA) --keypoints $(in0) --feature $(feature)");
  describe.when = "local", describe.per_sequence = describe.sharded = true;
  describe.stamp = {"describe.opts", "feature", "$(DESCRIBE_OPTS) $(DESCRIBE_OPTS_$(feature))", ""};
  RuleDecl describe_global = rule("describe", "histograms", {"manifest", "clouds"},
                                  "--manifest $(DATA) --sequence $(s) --feature $(feature)");
  describe_global.when = "global", describe_global.per_sequence = describe_global.sharded = true;
  describe_global.stamp = describe.stamp;
  RuleDecl cluster = rule("cluster", "dictionary", {"descriptors@train"},
                          "--descriptors $(in0) -k $(dictionary)$(if $(filter $(SEMLOC_GMM_ENCODERS),$(encoding)), --gmm)");
  cluster.when = "local";
  cluster.stamp = {"cluster.opts", "", "seed=$(SEED) $(CLUSTER_OPTS)", "--seed $(SEED) $(CLUSTER_OPTS)"};
  // the default (bow, no pyramid) is today's command: the encoder and the pyramid only when asked for
  RuleDecl encode = rule("encode", "histograms", {"descriptors", "dictionary", "keypoints"},
                         "--descriptors $(in0) --dictionary $(in1)$(if $(filter-out bow,$(encoding)), --encoder "
                         "$(encoding))$(if $(filter-out none,$(pyramid)), --pyramid $(pyramid) --keypoints $(in2))");
  encode.when = "local", encode.per_sequence = encode.sharded = true;
  encode.stamp = {"encode-$(encoding).opts", "", "$(ENCODE_OPTS) $(ENCODE_OPTS_$(encoding))", ""};
  RuleDecl train = rule("train", "model", {"histograms@train"},
                        "$(foreach h,$(in0),--histograms $(h)) --classifier $(classifier)");
  train.fused = true;
  train.stamp = {"train-$(classifier).opts", "", "seed=$(SEED) $(TRAIN_OPTS) $(TRAIN_OPTS_$(classifier))",
                 "--seed $(SEED) $(TRAIN_OPTS) $(TRAIN_OPTS_$(classifier))"};
  RuleDecl classify = rule("classify", "predictions@test", {"model", "histograms@test"},
                           "--model $(in0) $(foreach h,$(in1),--histograms $(h))");
  classify.fused = true;
  RuleDecl smooth = rule("smooth", "smoothed@test", {"predictions@test", "model", "manifest"},
                         "--predictions $(in0) --model $(in1) --manifest $(DATA) --method $(smoothing)");
  smooth.smoothing = "some", smooth.threads = false;
  smooth.stamp = {"smooth-$(smoothing).opts", "", "$(SMOOTH_OPTS)", ""};
  // the training histograms draw words.svg (a fused feature's: those of its first part); a smoothed run's
  // report draws the unsmoothed predictions in its timeline too
  RuleDecl score = rule("score", "report@test", {"predictions@test", "histograms@train"},
                        "--predictions $(in0) --train-histograms $(firstword $(in1)) --out-dir $(outdir) "
                        "--run-info $(run_info)");
  score.smoothing = "none", score.threads = false, score.fused = true;
  RuleDecl score_smoothed = score;
  score_smoothed.inputs = {"smoothed@test", "predictions@test", "histograms@train"};
  score_smoothed.args = "--predictions $(in0) --raw-predictions $(in1) --train-histograms $(firstword $(in2)) "
                        "--out-dir $(outdir) --run-info $(run_info)";
  score_smoothed.smoothing = "some";
  p.rules = {detect, describe, describe_global, cluster, encode, train, classify, smooth, score, score_smoothed};
  p.report_file = "report.json";
  return p;
}

/// The artifact name of an input or output ("histograms@train" -> "histograms").
std::string artifactOf(const std::string& ref) { return ref.substr(0, ref.find('@')); }


std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t i = 0; (i = s.find(from, i)) != std::string::npos; i += to.size()) s.replace(i, from.size(), to);
  return s;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

/// "a, b or c"
std::string orList(const std::vector<std::string>& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i == 0 ? "" : i + 1 == v.size() ? " or " : ", ") + v[i];
  return out;
}

/// Make functions over one cell: $(1)..$(n) the dimensions' values, $(n+1) the sequence.
class MakeWriter {
 public:
  explicit MakeWriter(const PipelineDecl& p) : p_(p) {
    for (std::size_t i = 0; i < p.dimensions.size(); ++i) index_[p.dimensions[i].name] = i + 1;
    seq_ = "$(" + std::to_string(p.dimensions.size() + 1) + ")";
    std::vector<std::string> a;
    for (std::size_t i = 1; i <= p.dimensions.size() + 1; ++i) a.push_back("$(" + std::to_string(i) + ")");
    args_ = join(a, ",");
  }
  const std::string& args() const { return args_; }
  std::string arg(const std::string& dim) const { return "$(" + std::to_string(index_.at(dim)) + ")"; }
  std::size_t index(const std::string& dim) const { return index_.at(dim); }
  /// $(detector) ... $(s) of a declaration's Make text -> the cell's arguments.
  std::string cell(std::string text, const std::string& seq) const {
    for (const auto& d : p_.dimensions) text = replaceAll(text, "$(" + d.name + ")", arg(d.name));
    return replaceAll(text, "$(s)", seq);
  }
  std::string isGlobal() const { return "$(call semloc_is_global," + arg("feature") + ")"; }
  std::string dir(const std::string& level) const {
    return level.empty() ? "$(RUNS)" : "$(call semloc_dir_" + level + "," + args_ + ")";
  }
  /// The sequence argument, $(n+1).
  const std::string& seq() const { return seq_; }
  /// The cell's arguments with `seq` for the sequence.
  std::string argsWith(const std::string& seq) const { return args_.substr(0, args_.rfind(',') + 1) + seq; }
  /// The path of an input/output reference ("histograms@train") in a rule over the cell.
  std::string path(const std::string& ref) const {
    const std::string s = seqOf(ref);
    return "$(call semloc_path_" + artifactOf(ref) + "," + argsWith(s.empty() ? seq_ : s) + ")";
  }
  /// The paths of a reference for each part of the cell's (fused) feature.
  std::string partPaths(const std::string& ref) const {
    const std::string s = seqOf(ref);
    std::string a = argsWith(s.empty() ? seq_ : s);
    const std::string f = arg("feature");
    a.replace(a.find(f), f.size(), "$(f)");
    return "$(foreach f,$(call semloc_parts," + f + "),$(call semloc_path_" + artifactOf(ref) + "," + a + "))";
  }
  /// "$(TRAIN_SEQ)" / "$(TEST_SEQ)" for "x@train" / "x@test", "" for "x".
  std::string seqOf(const std::string& ref) const {
    const auto at = ref.find('@');
    if (at == std::string::npos) return "";
    return ref.substr(at + 1) == "train" ? "$(TRAIN_SEQ)" : "$(TEST_SEQ)";
  }

 private:
  const PipelineDecl& p_;
  std::map<std::string, std::size_t> index_;
  std::string seq_, args_;
};

}  // namespace

const DimensionDecl& PipelineDecl::dimension(const std::string& name) const {
  for (const auto& d : dimensions)
    if (d.name == name) return d;
  throw Error("pipeline declaration: no dimension " + name);
}

const ArtifactDecl& PipelineDecl::artifact(const std::string& name) const {
  for (const auto& a : artifacts)
    if (a.name == name) return a;
  throw Error("pipeline declaration: no artifact " + name);
}

void checkPipeline(const PipelineDecl& p) {
  std::set<std::string> stages, made;
  for (const auto& s : p.stages) stages.insert(s.name);
  for (const auto& r : p.rules) {
    if (!stages.count(r.stage)) throw Error("pipeline declaration: rule of undeclared stage " + r.stage);
    p.artifact(artifactOf(r.output));
    made.insert(artifactOf(r.output));
  }
  for (const auto& r : p.rules)
    for (const auto& in : r.inputs)
      if (in != "manifest" && in != "clouds" && !made.count(artifactOf(in)))
        throw Error("pipeline declaration: " + r.stage + " reads " + in + ", which no rule makes");
  for (const auto& a : p.artifacts) {
    if (!a.level.empty()) p.dimension(a.level);
    if (a.level_global != "-" && !a.level_global.empty()) p.dimension(a.level_global);
  }
}

const PipelineDecl& pipeline() {
  static const PipelineDecl p = [] {
    auto d = declare();
    checkPipeline(d);
    return d;
  }();
  return p;
}

std::vector<std::string> choicesOf(const std::string& choices, FeatureFilter filter) {
  if (choices == "detector") return DetectorRegistry::instance().names();
  if (choices == "classifier") return ClassifierRegistry::instance().names();
  if (choices == "encoder") return EncoderRegistry::instance().names();
  if (choices == "smoothing") {
    std::vector<std::string> v{"none"};
    for (const auto& m : smoothingMethods()) v.push_back(m);
    return v;
  }
  if (choices == "feature") {
    std::vector<std::string> v;
    for (const auto& n : FeatureRegistry::instance().names()) {
      const auto& info = FeatureRegistry::instance().get(n);
      const bool global = info.make(resolveParams(info.params, {}, "feature " + n))->isGlobal();
      if (filter == FeatureFilter::all || (filter == FeatureFilter::global) == global) v.push_back(n);
    }
    return v;
  }
  if (choices.empty()) return {};
  throw Error("no choices of kind '" + choices + "' (known: detector, feature, encoder, classifier, smoothing)");
}

namespace {

/// stages and their cluster-job defaults
void makeStages(std::string& o, [[maybe_unused]] const PipelineDecl& p, [[maybe_unused]] const MakeWriter& w) {
  std::vector<std::string> all, make;
  for (const auto& s : p.stages) {
    all.push_back(s.name);
    if (s.in_make) make.push_back(s.name);
  }
  o += "SEMLOC_STAGES := " + join(all, " ") + "\nSEMLOC_MAKE_STAGES := " + join(make, " ") + "\n";
  for (const auto& s : p.stages)
    if (!s.memory.empty()) o += "MEM_" + s.name + " ?= " + s.memory + "\n";
  for (const auto& s : p.stages)
    if (s.serial) o += "CPUS_" + s.name + " ?= 1\n";
}

/// the plug-ins' names
void makePlugins(std::string& o, [[maybe_unused]] const PipelineDecl& p, [[maybe_unused]] const MakeWriter& w) {
  o += "\nSEMLOC_DETECTORS := " + join(choicesOf("detector"), " ") + "\n";
  o += "SEMLOC_FEATURES := " + join(choicesOf("feature"), " ") + "\n";
  o += "GLOBAL_FEATURES := " + join(choicesOf("feature", FeatureFilter::global), " ") + "\n";
  o += "SEMLOC_ENCODERS := " + join(choicesOf("encoder"), " ") + "\n";
  std::vector<std::string> gmm;
  for (const auto& n : EncoderRegistry::instance().names()) {
    const auto& info = EncoderRegistry::instance().get(n);
    if (info.make(resolveParams(info.params, {}, "encoder " + n))->needsGmm()) gmm.push_back(n);
  }
  o += "SEMLOC_GMM_ENCODERS := " + join(gmm, " ") + "\n";
  std::vector<std::string> sig;
  for (const auto& n : EncoderRegistry::instance().names()) {
    const auto& info = EncoderRegistry::instance().get(n);
    if (!info.make(resolveParams(info.params, {}, "encoder " + n))->nonNegative()) sig.push_back(n);
  }
  o += "SEMLOC_SIGNED_ENCODERS := " + join(sig, " ") + "\n";
  o += "SEMLOC_CLASSIFIERS := " + join(choicesOf("classifier"), " ") + "\n";
  o += "SEMLOC_SMOOTHING := " + join(choicesOf("smoothing"), " ") + "\n";
  o += "semloc_is_global = $(filter $(1),$(GLOBAL_FEATURES))\n";
  o += "# the parts of a fused feature (FEAT=a+b): a b; a plain feature is its one part\n";
  o += "semloc_parts = $(subst +, ,$(1))\n";
}

/// the dimensions: defaults, checks, grid lists
void makeDimensions(std::string& o, [[maybe_unused]] const PipelineDecl& p, [[maybe_unused]] const MakeWriter& w) {
  o += "\n# the dimensions of a run, in the order of its folders\nSEMLOC_DIMENSIONS :=";
  for (const auto& d : p.dimensions) o += " " + d.make_var;
  o += "\n";
  for (const auto& d : p.dimensions) {
    o += d.make_var + " ?= " + d.defaults + "\n";
    if (!d.grid_var.empty()) o += d.grid_var + " ?= " + d.grid_default + "\n";
    if (!d.grid_var_signed.empty()) o += d.grid_var_signed + " ?= " + d.grid_default_signed + "\n";
    if (d.numeric) {
      o += "$(call semloc_decimal,$(" + d.make_var + ")," + d.make_var + ")\n";
      if (!d.grid_var.empty())
        o += "$(foreach x,$(" + d.grid_var + "),$(call semloc_decimal,$(x)," + d.grid_var + "))\n";
    }
    if (d.choices == "smoothing") {  // checked by Make: it names a folder before any stage runs
      const auto c = choicesOf("smoothing");
      std::vector<std::string> methods(c.begin() + 1, c.end());
      o += "$(if $(filter-out 1,$(words $(" + d.make_var + ")))$(filter-out $(SEMLOC_SMOOTHING),$(" + d.make_var +
           ")),$(error " + d.make_var + "=$(" + d.make_var + "): expected " + orList(c) + "))\n";
      o += "$(foreach m,$(" + d.grid_var + "),$(if $(filter $(filter-out none,$(SEMLOC_SMOOTHING)),$(m)),,$(error " +
           d.grid_var + ": '$(m)' is not " + orList(methods) + ")))\n";
    }
  }
}

/// folders and artifacts
void makePaths(std::string& o, [[maybe_unused]] const PipelineDecl& p, [[maybe_unused]] const MakeWriter& w) {
  o += "\n# the folder of each dimension over a cell ($(1).. the dimensions, then the sequence)\n";
  std::string prev;
  for (const auto& d : p.dimensions) {
    const std::string v = w.arg(d.name);
    const std::string seg = replaceAll(d.segment, "$(v)", v), seg_g = replaceAll(d.segment_global, "$(v)", v);
    std::string s = seg == seg_g ? "/" + seg
                    : "$(if " + w.isGlobal() + "," + (seg_g.empty() ? "" : "/" + seg_g) + ",/" + seg + ")";
    if (!d.none_value.empty())
      s = "$(if $(filter-out " + d.none_value + ",$(or " + v + "," + d.none_value + "))," + s + ")";
    o += "semloc_dir_" + d.name + " = " + w.dir(prev) + s + "\n";
    prev = d.name;
  }
  o += "# the artifacts over a cell\n";
  for (const auto& a : p.artifacts) {
    const std::string file = "/" + w.cell(a.file, w.seq());
    std::string path = w.dir(a.level) + file;
    if (a.level_global != a.level)
      path = "$(if " + w.isGlobal() + "," + (a.level_global == "-" ? std::string() : w.dir(a.level_global) + file) +
             "," + path + ")";
    o += "semloc_path_" + a.name + " = " + path + "\n";
  }
}

/// the run record (score --run-info; report.json "run")
void makeRunRecord(std::string& o, [[maybe_unused]] const PipelineDecl& p, [[maybe_unused]] const MakeWriter& w) {
  o += "\n# the run record of a cell\nsemloc_run_info = '{";
  for (const auto& d : p.dimensions) {
    const std::string v = d.none_value.empty() ? w.arg(d.name) : "$(or " + w.arg(d.name) + "," + d.none_value + ")";
    const std::string val = d.value_global.empty() ? v : "$(if " + w.isGlobal() + "," + d.value_global + "," + v + ")";
    o += "\"" + d.run_key + "\":" + (d.numeric ? val : "\"" + val + "\"") + "$(comma)";
  }
  o += "\"train\":\"$(TRAIN_SEQ)\"$(comma)\"test\":\"$(TEST_SEQ)\"}'\n";
}

/// one rule set per declared rule
void makeRules(std::string& o, [[maybe_unused]] const PipelineDecl& p, [[maybe_unused]] const MakeWriter& w) {
  o += "\n# the rules: $(call semloc_rule_<n>,cell...,sequence) defines one artifact's rule and writes its stamp\n";
  for (std::size_t i = 0; i < p.rules.size(); ++i) {
    const RuleDecl& r = p.rules[i];
    const ArtifactDecl& out = p.artifact(artifactOf(r.output));
    std::string target = w.path(r.output);
    const std::string outdir = target;
    if (out.kind.empty()) target += "/" + p.report_file;
    std::vector<std::string> prereqs;
    std::string args = r.args;
    for (std::size_t k = 0; k < r.inputs.size(); ++k) {
      const std::string& in = r.inputs[k];
      const std::string path = in == "manifest" ? "$(DATA)"
                               : in == "clouds" ? "$$(SEMLOC_CLOUDS_" + w.seq() + ")"
                               : r.fused && artifactOf(in) == "histograms" ? w.partPaths(in)
                                                                            : w.path(in);
      prereqs.push_back(path);
      args = replaceAll(args, "$(in" + std::to_string(k) + ")", path);
    }
    std::string stamp_path;
    if (!r.stamp.file.empty()) {
      stamp_path = w.dir(r.stamp.level) + "/" + w.cell(r.stamp.file, "");
      prereqs.push_back(stamp_path);
      args += " " + w.cell(r.stamp.args.empty() ? r.stamp.content : r.stamp.args, "");
    }
    args = replaceAll(args, "$(outdir)", outdir);
    args = replaceAll(args, "$(run_info)", "$(call semloc_run_info," + w.args() + ")");
    args = w.cell(args, w.seq());
    o += "define semloc_rule_" + std::to_string(i) + " # " + r.stage + " -> " + r.output + "\n";
    if (!stamp_path.empty())
      o += "$(if $(SEMLOC_NO_STAMPS),,$(call write_stamp," + stamp_path + "," + w.cell(r.stamp.content, "") + "))\n";
    if (r.sharded) {
      o += "$(call sharded_rule," + target + "," + join(prereqs, " ") + "," + r.stage + "," + args + ")\n";
    } else {
      o += target + ": " + join(prereqs, " ") + " | $(BUILD_STAMP)\n";
      o += "\t$(call " + std::string(r.threads ? "STAGE" : "STAGE_NOTHREADS") + "," + r.stage + ") " + args +
           (out.kind.empty() ? "" : " --out $$@") + "\n";
    }
    o += "endef\n";
  }
}

/// a run: every rule from the manifest to the report, each defined once.
/// Upstream (the rules of local or of global features only: detect ...
/// encode) runs once per part of the feature, each part in its own run;
/// downstream (train ... score) once, in the cell's own folders.
void makeRuns(std::string& o, [[maybe_unused]] const PipelineDecl& p, [[maybe_unused]] const MakeWriter& w) {
  o += "\n# $(call semloc_run,cell...): every rule of one run (defined once however many runs need it)\n";
  const std::size_t n = p.dimensions.size();
  for (const std::string part : {"local", "global", "any"}) {
    o += "semloc_run_" + std::string(part == "any" ? "down" : part) + " =";
    for (std::size_t i = 0; i < p.rules.size(); ++i) {
      const RuleDecl& r = p.rules[i];
      if (r.when != part) continue;
      std::string seq = r.per_sequence ? "$(s)" : w.seqOf(r.output);
      if (seq.empty()) seq = "$(TRAIN_SEQ)";
      const std::string cellargs = w.argsWith(seq);
      const std::string key = "$(call semloc_path_" + artifactOf(r.output) + "," + cellargs + ")";
      std::string call = "$(call semloc_once," + key + ",semloc_rule_" + std::to_string(i) + "," + cellargs + ")";
      if (r.per_sequence) call = "$(foreach s,$(sort $(TRAIN_SEQ) $(TEST_SEQ))," + call + ")";
      const std::string m = w.arg("smoothing");
      if (r.smoothing == "some") call = "$(if $(filter-out none," + m + ")," + call + ")";
      if (r.smoothing == "none") call = "$(if $(filter none," + m + ")," + call + ")";
      o += " \\\n  " + call;
    }
    o += "\n";
  }
  std::vector<std::string> a, up;
  for (std::size_t i = 1; i <= n; ++i) {
    const std::string v = i == n ? "$(or $(" + std::to_string(i) + "),none)" : "$(" + std::to_string(i) + ")";
    a.push_back(v);
    up.push_back(p.dimensions[i - 1].name == "feature" ? "$(f)" : v);
  }
  o += "semloc_run = $(foreach f,$(call semloc_parts,$(" + std::to_string(w.index("feature")) +
       ")),$(if $(call semloc_is_global,$(f)),$(call semloc_run_global," + join(up, ",") +
       "),$(call semloc_run_local," + join(up, ",") + ")))$(call semloc_run_down," + join(a, ",") + ")\n";
}

/// the run the variables name (Makefile.pipeline's `all` and `localize`)
void makeThisRun(std::string& o, [[maybe_unused]] const PipelineDecl& p, [[maybe_unused]] const MakeWriter& w) {
  std::string vars;
  for (const auto& d : p.dimensions) vars += "$(" + d.make_var + "),";
  o += "# the run of the variables " + join([&] {
    std::vector<std::string> v;
    for (const auto& d : p.dimensions) v.push_back(d.make_var);
    return v;
  }(), " ") + "\n";
  o += "semloc_this_run = $(call semloc_run," + vars.substr(0, vars.size() - 1) + ")\n";
  o += "semloc_this_report = $(call semloc_path_report," + vars + "$(TEST_SEQ))\n";
  o += "semloc_this_model = $(call semloc_path_model," + vars + "$(TEST_SEQ))\n";
}

/// the grid's cells: every combination of the grid lists, then the global row
void makeGrid(std::string& o, [[maybe_unused]] const PipelineDecl& p, [[maybe_unused]] const MakeWriter& w) {
  o += "\n# the grid: the report of every cell (defining its rules)\n";
  auto cells = [&](bool global) {
    std::string body = "$(eval $(call semloc_run";
    std::string args;
    for (const auto& d : p.dimensions) args += ",$(" + d.make_var + "_)";
    body += args + "))$(call semloc_path_report" + args + ",$(TEST_SEQ))/" + p.report_file;
    for (auto it = p.dimensions.rbegin(); it != p.dimensions.rend(); ++it) {
      std::string list = "$(" + it->grid_var + ")";
      if (!it->grid_var_signed.empty())
        list = "$(if $(filter $(SEMLOC_SIGNED_ENCODERS),$(" + p.dimension("encoding").make_var + "_)),$(" +
               it->grid_var_signed + ")," + list + ")";
      if (global && !it->value_global.empty()) list = it->value_global;
      if (global && it->name == "feature") list = "$(GRID_GLOBAL)";
      if (it->grid_with_none) list = it->none_value + " $(filter-out " + it->none_value + "," + list + ")";
      body = "$(foreach " + it->make_var + "_," + list + "," + body + ")";
    }
    return body;
  };
  o += "semloc_grid_reports = " + cells(false) + " \\\n  " + cells(true) + "\n";
  o += "GRID_GLOBAL ?= " + join(choicesOf("feature", FeatureFilter::global), " ") + "\n";
}


}  // namespace

std::string makeFragment(const PipelineDecl& p) {
  checkPipeline(p);
  const MakeWriter w(p);
  std::string o =
      "# Generated by semloc-pipeline from the pipeline's declaration (core/pipeline/src/declared.cpp)\n"
      "# and the plug-in registries: do not edit. Makefile.pipeline includes it from $(BUILD).\n"
      "SEMLOC_DECLARED := 1\n\n";
  makeStages(o, p, w);
  makePlugins(o, p, w);
  makeDimensions(o, p, w);
  makePaths(o, p, w);
  makeRunRecord(o, p, w);
  makeRules(o, p, w);
  makeRuns(o, p, w);
  makeThisRun(o, p, w);
  makeGrid(o, p, w);
  return o;
}


Json pipelineJson(const PipelineDecl& p) {
  Json j;
  for (const auto& s : p.stages)
    j["stages"].push_back({{"name", s.name}, {"summary", s.summary}, {"in_make", s.in_make}, {"memory", s.memory},
                           {"serial", s.serial}});
  for (const auto& d : p.dimensions) {
    Json dj = {{"name", d.name}, {"variable", d.make_var}, {"run_key", d.run_key}, {"default", d.defaults},
               {"grid_variable", d.grid_var}, {"grid_default", d.grid_default}, {"segment", d.segment},
               {"segment_global", d.segment_global}, {"choices", choicesOf(d.choices)}};
    j["dimensions"].push_back(dj);
  }
  for (const auto& a : p.artifacts)
    j["artifacts"].push_back({{"name", a.name}, {"folder", a.level}, {"file", a.file}, {"folder_global", a.level_global},
                              {"kind", a.kind}});
  for (const auto& r : p.rules)
    j["rules"].push_back({{"stage", r.stage}, {"output", r.output}, {"inputs", r.inputs}, {"args", r.args},
                          {"features", r.when}, {"smoothing", r.smoothing}, {"per_sequence", r.per_sequence},
                          {"sharded", r.sharded}, {"stamp", r.stamp.file.empty() ? Json() : Json(r.stamp.content)}});
  j["global_features"] = choicesOf("feature", FeatureFilter::global);
  return j;
}

}  // namespace semloc
