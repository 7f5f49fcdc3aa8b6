// import-features: a per-frame feature matrix made by another tool -> histograms artifact
#include "semloc/import.hpp"
#include "semloc/stage_options.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("import-features",
               "Import a per-frame feature matrix made by another tool (a global descriptor, a CNN embedding, ...)\n"
               "for one manifest sequence, as a histograms artifact (encoding \"imported\") that train, validate,\n"
               "classify, smooth and score read. Formats by extension: .csv (frame id, then the values; optional\n"
               "header line), .npy (2-D float32/float64; ids from --ids or manifest order), .h5/.hdf5 (--dataset;\n"
               "ids from --ids-dataset, --ids or manifest order). Every frame of the sequence needs exactly one row.");
  ImportFeaturesStageOptions o;
  bindOptions(cli, o);
  return cli.run(argc, argv, [&] {
    const auto t = importFeatures(o.import, stageProvenance(cli.name(), o), o.out);
    cli.report("wrote " + o.out + ": " + std::to_string(t.frames) + " frames of dimension " + std::to_string(t.dim) +
               " from " + o.import.matrix + " (" + t.format + ", ids: " + t.ids_from + "; " +
               std::to_string(t.zero_rows) + " all-zero rows) (" + formatSeconds(t.seconds) + ")");
    if (t.negative > 0)
      cli.report("note: " + std::to_string(t.negative) +
                 " negative values: classifier svm (chi-square kernel) and knn with distance=chi2 need values >= 0; "
                 "knn --param distance=l2 takes them");
  });
}
