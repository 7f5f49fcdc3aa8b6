// import-features: a per-frame feature matrix made by another tool -> histograms artifact
#include "semloc/import.hpp"
#include "semloc/stage.hpp"

int main(int argc, char** argv) {
  using namespace semloc;
  StageCli cli("import-features",
               "Import a per-frame feature matrix made by another tool (a global descriptor, a CNN embedding, ...)\n"
               "for one manifest sequence, as a histograms artifact (encoding \"imported\") that train, validate,\n"
               "classify, smooth and score read. Formats by extension: .csv (frame id, then the values; optional\n"
               "header line), .npy (2-D float32/float64; ids from --ids or manifest order), .h5/.hdf5 (--dataset;\n"
               "ids from --ids-dataset, --ids or manifest order). Every frame of the sequence needs exactly one row.");
  ImportOptions o;
  std::string out;
  auto& a = cli.app();
  a.add_option("--manifest", o.manifest, "dataset manifest (.json)")->required();
  a.add_option("--sequence", o.sequence, "sequence of the manifest the rows belong to")->required();
  a.add_option("--matrix", o.matrix, "feature matrix: .csv, .npy, .h5 or .hdf5")->required();
  a.add_option("--ids", o.ids, "text file of frame ids, one per matrix row (.npy, HDF5; default: manifest order)");
  a.add_option("--dataset", o.dataset, "HDF5: the N x D numeric dataset");
  a.add_option("--ids-dataset", o.ids_dataset, "HDF5: the frame ids, a 1-D fixed-length string dataset");
  a.add_option("--feature", o.feature, "what the columns are (the histograms' feature attribute; train and test "
                                       "must agree)")
      ->capture_default_str();
  a.add_option("--out", out, "histograms artifact to write (.h5)")->required();
  return cli.run(argc, argv, [&] {
    Provenance prov{"import-features", Json::object()};
    const auto t = importFeatures(o, prov, out);
    cli.report("wrote " + out + ": " + std::to_string(t.frames) + " frames of dimension " + std::to_string(t.dim) +
               " from " + o.matrix + " (" + t.format + ", ids: " + t.ids_from + "; " + std::to_string(t.zero_rows) +
               " all-zero rows) (" + formatSeconds(t.seconds) + ")");
    if (t.negative > 0)
      cli.report("note: " + std::to_string(t.negative) +
                 " negative values: classifier svm (chi-square kernel) and knn with distance=chi2 need values >= 0; "
                 "knn --param distance=l2 takes them");
  });
}
