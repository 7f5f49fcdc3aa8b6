#pragma once
// The pipeline, declared once: its stages, the artifacts they exchange, the
// dimensions of a run and where each one reaches a path, and the options
// tracked by stamps. Makefile.pipeline's rules, the run record, the grid's
// cells and the tools' stage lists are generated from this declaration
// (`semloc-pipeline mk`, `semloc-pipeline stages`, ...), never written again
// by hand. docs/architecture.md says how to add a stage or a dimension.
#include <string>
#include <vector>

#include "semloc/schema.hpp"

namespace semloc {

/// A dimension of a run: one Make variable, one key of the run record, one
/// path segment (or none). Dimensions are listed in the order of the run
/// folders: data / detector / feature / dictionary / encoding / pyramid /
/// classifier / smoothing.
struct DimensionDecl {
  std::string name;        // "detector"
  std::string make_var;    // "DET": the variable users set
  std::string run_key;     // "detector": its key in the run record (report.json "run")
  std::string defaults;    // "us": the variable's default
  std::string grid_var;    // "GRID_DETS": its list in the grid ("" = not a grid dimension)
  std::string grid_default;
  /// The path segment below the previous dimension's folder, in Make syntax
  /// over $(v) (this dimension's value): "$(v)", "dict-$(TRAIN_SEQ)-k$(v)";
  /// segment_global: the same for a global feature's run ("global", "fit-$(TRAIN_SEQ)"; "" = no segment).
  std::string segment, segment_global;
  /// The run record's value for a global feature's run ("none", "0"; "" = the value).
  std::string value_global;
  /// The value that adds no segment ("none" for smoothing, "bow" for the encoding).
  std::string none_value;
  bool numeric = false;    // a plain decimal (K): checked, and a number in the run record
  /// Where its choices come from: "detector", "feature", "encoder",
  /// "classifier", "smoothing" (plug-in registries) or "" (free: a number, a
  /// pyramid's spec).
  std::string choices;
  /// The grid always holds the none_value's run beside its list (smoothing:
  /// the unsmoothed run is what the smoothed ones are compared with).
  bool grid_with_none = false;
  /// The grid list (and its default) used instead of grid_var in the cells of
  /// a signed encoding (vlad, fisher: Encoder::nonNegative() false), which the
  /// histogram kernels refuse ("" = grid_var everywhere).
  std::string grid_var_signed, grid_default_signed;
};

/// An artifact: a file in the folder of one dimension, named by a pattern
/// over the sequence ($(s)); a global feature's run may keep it elsewhere.
struct ArtifactDecl {
  std::string name;        // "keypoints"
  std::string level;       // the dimension whose folder holds it ("" = the data's run folder)
  std::string file;        // "keypoints-$(s).h5"
  std::string level_global;  // for a global feature's run ("-" = the artifact does not exist there)
  std::string kind;        // its schema kind (semloc_kind), "" for a folder
};

/// Options of a rule tracked by a stamp file: rewritten only when its content
/// changes, so that a change reruns what depends on it and nothing else.
struct StampDecl {
  std::string file;        // in the folder of `level`: "detect.opts", "train-$(classifier).opts" ("" = none)
  std::string level;       // "" = the data's run folder
  std::string content;     // in Make syntax: "$(DETECT_OPTS) $(DETECT_OPTS_$(detector))"
  std::string args;        // what the command gets of it ("" = the content)
};

/// One rule of a stage: which artifact it makes from which, with which options.
struct RuleDecl {
  std::string stage;       // the executable
  std::string output;      // artifact made ("predictions@test": of the test sequence)
  /// Inputs: artifact names, "artifact@train" / "@test" for another sequence's,
  /// "manifest", "clouds" (the sequence's source files).
  std::vector<std::string> inputs;
  /// The command's options, in Make syntax: $(in0) $(in1)... the inputs, $(s) the
  /// sequence, $(<dimension name>) a value, $(outdir) a folder output, $(run_info)
  /// the run record; then the stamp's options, then --out (for a file output).
  std::string args;
  std::string when = "any";       // "local" | "global" feature runs | "any"
  std::string smoothing = "any";  // the run's smoothing: "none" | "some" | "any"
  bool per_sequence = false;      // one rule per sequence (train and test)
  bool sharded = false;           // SHARDS=n: n jobs on frame ranges, joined by merge
  bool threads = true;            // takes --threads
  /// Its "histograms" inputs are one per part of a fused feature (FEAT=a+b:
  /// the histograms of a and of b, each of its own run); one for a plain one.
  bool fused = false;
  StampDecl stamp;
};

struct StageDecl {
  std::string name;
  std::string summary;
  bool in_make = true;     // run by Makefile.pipeline (localize, validate... are run by hand)
  std::string memory;      // MEM_<stage> default for cluster jobs
  bool serial = false;     // one core (CPUS_<stage> = 1)
};

struct PipelineDecl {
  std::vector<StageDecl> stages;
  std::vector<DimensionDecl> dimensions;
  std::vector<ArtifactDecl> artifacts;
  std::vector<RuleDecl> rules;
  std::string report_file;  // what score writes in a report folder, Make's target for it
  const DimensionDecl& dimension(const std::string& name) const;
  const ArtifactDecl& artifact(const std::string& name) const;
};

/// The declaration (checked: every rule's inputs are artifacts some rule makes).
const PipelineDecl& pipeline();
/// Throws unless every rule is of a declared stage, makes a declared artifact
/// and reads only artifacts some rule makes (or the manifest and its clouds).
void checkPipeline(const PipelineDecl& p);

/// Names a dimension's value may take, from the plug-in registries
/// ("feature": every feature; `global_only` / local only with filter).
enum class FeatureFilter { all, local, global };
std::vector<std::string> choicesOf(const std::string& choices, FeatureFilter filter = FeatureFilter::all);

/// The Make fragment Makefile.pipeline includes ($(BUILD)/pipeline.mk).
std::string makeFragment(const PipelineDecl& p);

/// The declaration as JSON (`semloc-pipeline json`), with the registries' choices.
Json pipelineJson(const PipelineDecl& p);

/// Characters a Make target or prerequisite cannot carry (whitespace aside):
/// refused in a manifest's file names by semloc-clouds, and in WORK, DATA,
/// BUILD and GRID_OUT by Make's own list (pipelines/config.mk, which must check
/// BUILD before the build exists; a test checks the two lists agree).
inline constexpr const char* kMakeUnsafeChars = ":;%$#'\"\\*?[](){}|&<>=,`";

}  // namespace semloc
