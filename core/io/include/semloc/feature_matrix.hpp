#pragma once
// Per-frame feature matrices made by another tool (a global descriptor, a CNN
// embedding, grey + depth histograms), read for `import-features`:
//
//   CSV    one row per frame: frame id, then the D values ("id,v1,...,vD");
//          an optional header line; blank lines skipped; CRLF accepted
//   .npy   NumPy's format, version 1, 2 or 3: a 2-D '<f4' or '<f8' array,
//          C or Fortran order; no frame ids (an ids file, or manifest order)
//   HDF5   an N x D numeric dataset; ids from a fixed-length string dataset,
//          an ids file, or manifest order
//
// The CSV, npy and ids parsers are pure functions over text/bytes (the fuzz
// target "matrix" calls them); every error is a semloc::Error naming `name`
// and what is wrong (the line for CSV and ids files). Every value must be
// finite and within float32's range: the matrix is stored as float32.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "semloc/matrix.hpp"

namespace semloc {

/// A feature matrix as read: rows x cols values, and the frame id of each row
/// when the format carries ids (`ids` empty otherwise).
struct FeatureRows {
  Matrix values;                  // rows x cols, row-major float32
  std::vector<std::string> ids;   // one per row, or empty
  std::vector<std::size_t> lines; // where row i came from (1-based line of a CSV or ids file), or empty
};

/// A CSV matrix: first field the frame id, then the values (comma-separated,
/// spaces around a field ignored, an id may be in double quotes). The first
/// non-blank line is a header when its first field is empty (pandas'
/// `to_csv`) or none of its other fields is a number; a line with some
/// numbers and some other fields there is an error. Every row has the same
/// number of fields, at least 2.
FeatureRows parseFeatureCsv(std::string_view text, const std::string& name);

/// A .npy file's bytes: magic "\x93NUMPY", version 1.0, 2.0 or 3.0, a header
/// dict of exactly descr ('<f4' or '<f8'), fortran_order (True/False) and
/// shape (2 integers, D >= 1), then exactly rows * cols * itemsize bytes.
/// Anything else (big-endian, integers, 1-D or 3-D, pickled objects, extra
/// or missing bytes) is refused, saying what was found.
FeatureRows parseNpy(std::string_view bytes, const std::string& name);

/// A text file of frame ids, one per line (surrounding spaces trimmed, CRLF
/// accepted, blank lines skipped); `lines` holds each id's line.
FeatureRows parseIdList(std::string_view text, const std::string& name);

/// An HDF5 file's N x D numeric dataset (float or integer; read as float32,
/// each value checked) and, when `ids_dataset` is not empty, its frame ids: a
/// 1-D dataset of N fixed-length strings (variable-length strings are
/// refused: they live in HDF5's unchecksummed global heap; h5py writes
/// fixed-length ones from a numpy 'S' array).
FeatureRows readFeatureH5(const std::string& path, const std::string& dataset, const std::string& ids_dataset);

/// Rows in frame order: row i of the result is the row whose id is
/// frame_ids[i]. Every frame must have exactly one row and every id must be a
/// frame's; otherwise one error naming `name`, `what` (e.g. "sequence 'train'
/// of m.json") and the missing, duplicate and unknown ids (with their lines
/// when known, at most 5 of each). `ids_name` names the source of the ids in
/// messages (the matrix itself or an ids file).
Matrix alignRows(const Matrix& values, const std::vector<std::string>& ids, const std::vector<std::size_t>& lines,
                 const std::vector<std::string>& frame_ids, const std::string& ids_name, const std::string& what);

}  // namespace semloc
