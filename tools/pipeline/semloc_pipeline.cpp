// semloc-pipeline: the one query command over the pipeline's declaration and
// the plug-in registries. Make includes what `mk` writes; the tools ask
// `stages` and `choices` instead of keeping lists or reading help texts.
//
//   semloc-pipeline mk [--out FILE]          the Make fragment (atomic write; stdout without --out)
//   semloc-pipeline stages [--make]          the stages (those Makefile.pipeline runs), one per line
//   semloc-pipeline choices KIND [--global | --local]
//                                            detector | feature | classifier | smoothing names
//   semloc-pipeline json                     the whole declaration as JSON
#include <iostream>

#include "semloc/declared.hpp"
#include "semloc/error.hpp"
#include "semloc/files.hpp"
#include "semloc/stage.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("semloc-pipeline", "The pipeline's declaration and the plug-ins' names, for Make and the tools");
  auto& a = cli.app();
  a.require_subcommand(1);
  std::string out, kind;
  bool make_only = false, global = false, local = false;
  auto* mk = a.add_subcommand("mk", "the Make fragment Makefile.pipeline includes ($(BUILD)/pipeline.mk)");
  mk->add_option("--out", out, "file to write (atomically); stdout without");
  auto* stages = a.add_subcommand("stages", "the stages, one per line, in pipeline order");
  stages->add_flag("--make", make_only, "only those Makefile.pipeline runs");
  auto* choices = a.add_subcommand("choices", "the names a dimension's value may take, one per line");
  choices->add_option("kind", kind, "detector | feature | classifier | smoothing")->required();
  auto* g = choices->add_flag("--global", global, "features: global ones only");
  choices->add_flag("--local", local, "features: local ones only")->excludes(g);
  auto* json = a.add_subcommand("json", "the declaration as JSON (stages, dimensions, artifacts, rules)");
  return cli.run(argc, argv, [&] {
    const PipelineDecl& p = pipeline();
    if (mk->parsed()) {
      const std::string text = makeFragment(p);
      if (out.empty()) std::cout << text;
      else writeFileAtomic(out, text);
    } else if (stages->parsed()) {
      for (const auto& s : p.stages)
        if (!make_only || s.in_make) std::cout << s.name << "\n";
    } else if (choices->parsed()) {
      if ((global || local) && kind != "feature") throw Error("--global and --local are for features only");
      const auto f = global ? FeatureFilter::global : local ? FeatureFilter::local : FeatureFilter::all;
      for (const auto& n : choicesOf(kind, f)) std::cout << n << "\n";
    } else if (json->parsed()) {
      std::cout << pipelineJson(p).dump(2) << "\n";
    }
  });
}
