#pragma once
// import-features: a per-frame feature matrix made by another tool (a global
// descriptor, a CNN embedding, grey + depth histograms) written as a
// histograms artifact (encoding "imported") for one manifest sequence, so that
// train, validate, classify, smooth and score run on it as on encode's or
// describe's. Formats and rules: semloc/feature_matrix.hpp, docs/pipeline.md.
#include <cstddef>
#include <string>

#include "semloc/schema.hpp"

namespace semloc {

/// The histograms' encoding attribute of an imported matrix.
inline constexpr const char* kImportedEncoding = "imported";

struct ImportOptions {
  std::string manifest, sequence;
  std::string matrix;        // .csv, .npy or .h5/.hdf5 (by extension)
  std::string ids;           // text file of frame ids, one per row (npy, h5); "" = none
  std::string dataset;       // h5: the N x D dataset (required there)
  std::string ids_dataset;   // h5: the frame ids' string dataset; "" = none
  std::string feature = "imported";  // the histograms' feature attribute: what the columns are
};

struct ImportTotals {
  std::size_t frames = 0, dim = 0;
  std::size_t negative = 0;   // values < 0 (the chi-square kernel of svm and knn's chi2 refuse them)
  std::size_t zero_rows = 0;  // frames whose row is all zeros
  std::string format;         // csv | npy | h5
  std::string ids_from;       // where the frame ids came from: csv | ids file | ids dataset | manifest order
  double seconds = 0;
};

/// "csv", "npy" or "h5" by the extension of `path` (case-insensitive; .hdf5,
/// .he5 too); throws naming the file otherwise.
std::string featureMatrixFormat(const std::string& path);

/// Read the matrix (and ids), match its rows to the manifest sequence's frames
/// by id (manifest order when there are no ids: then the row count must be
/// the frame count), and write the histograms artifact `out` atomically.
/// `prov` gives stage and params; the manifest, the matrix and the ids file
/// are appended to its inputs, with the XXH3-64 of the very bytes parsed.
/// Throws semloc::Error naming the file and what is wrong; nothing is
/// written then.
ImportTotals importFeatures(const ImportOptions& o, Provenance prov, const std::string& out);

}  // namespace semloc
