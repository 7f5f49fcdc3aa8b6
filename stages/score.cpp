// score: metrics of a predictions artifact -> report.json, report.md, confusion.svg
#include <filesystem>
#include <iostream>

#include "semloc/error.hpp"
#include "semloc/hash.hpp"
#include "semloc/report.hpp"
#include "semloc/schema.hpp"
#include "semloc/stage.hpp"

int main(int argc, char** argv) {
  semloc::StageCli cli("score",
                       "Score a predictions artifact against its truth labels: writes "
                       "report.json, report.md and confusion.svg to --out-dir and prints the "
                       "Markdown report");
  std::string predictions, out_dir, title, run_info;
  cli.app().add_option("--predictions", predictions, "predictions artifact (.h5) from classify")->required();
  cli.app().add_option("--out-dir", out_dir, "folder for report.json, report.md, confusion.svg")->required();
  cli.app().add_option("--title", title, "report title (default: from --run-info or the file name)");
  cli.app().add_option("--run-info", run_info,
                       "JSON object describing the run, stored as \"run\" in report.json, e.g. "
                       "'{\"detector\":\"harris3d\",\"feature\":\"shot\",\"k\":100,\"classifier\":\"svm\"}'");
  return cli.run(argc, argv, [&] {
    semloc::Json run = nullptr;
    if (!run_info.empty()) {
      try {
        run = semloc::Json::parse(run_info);
      } catch (const std::exception& e) {
        throw semloc::Error("--run-info: not valid JSON (" + std::string(e.what()) + "): " + run_info);
      }
      if (!run.is_object()) throw semloc::Error("--run-info: must be a JSON object, got: " + run_info);
    }
    if (!std::filesystem::is_regular_file(predictions))
      semloc::fail(predictions, "no such predictions file");
    const semloc::PredictionArtifact p = semloc::readPredictions(predictions);
    const semloc::Report report =
        semloc::buildReport(p, predictions, semloc::inputRecord(predictions), title, run);
    const std::string md = semloc::writeReport(out_dir, report);
    std::cout << md << std::flush;
    const std::filesystem::path d(out_dir);
    cli.report("accuracy " + std::to_string(report.metrics.accuracy) + " on " +
               std::to_string(report.metrics.n_frames) + " frames; wrote " +
               (d / "report.json").string() + ", " + (d / "report.md").string() + ", " +
               (d / "confusion.svg").string());
  });
}
