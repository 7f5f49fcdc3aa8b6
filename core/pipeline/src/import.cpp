#include "semloc/import.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "semloc/error.hpp"
#include "semloc/feature_matrix.hpp"
#include "semloc/hash.hpp"
#include "semloc/manifest.hpp"

namespace semloc {

namespace {

std::string readBytes(const std::string& path, const char* what) {
  if (!std::filesystem::is_regular_file(path)) fail(path, std::string("no such ") + what + " file");
  std::ifstream in(path, std::ios::binary);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail(path, std::string("cannot read the ") + what + " file");
  return s;
}

Json record(const std::string& path, const std::string& bytes) {
  return {{"path", path}, {"xxh3_64", hashBytes(bytes.data(), bytes.size())}};
}

}  // namespace

std::string featureMatrixFormat(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".csv") return "csv";
  if (ext == ".npy") return "npy";
  if (ext == ".h5" || ext == ".hdf5" || ext == ".he5") return "h5";
  fail(path, "unknown matrix format '" + ext + "': the extension must be .csv, .npy, .h5 or .hdf5");
}

ImportTotals importFeatures(const ImportOptions& o, Provenance prov, const std::string& out) {
  const auto t0 = std::chrono::steady_clock::now();
  ImportTotals t;
  t.format = featureMatrixFormat(o.matrix);
  if (o.feature.empty()) throw Error("--feature must not be empty");
  if (t.format != "h5" && !o.dataset.empty())
    throw Error("--dataset names a dataset of an HDF5 matrix; " + o.matrix + " is " + t.format);
  if (t.format != "h5" && !o.ids_dataset.empty())
    throw Error("--ids-dataset names a dataset of an HDF5 matrix; " + o.matrix + " is " + t.format);
  if (t.format == "h5" && o.dataset.empty())
    throw Error("--dataset is required for an HDF5 matrix (" + o.matrix + "): the N x D dataset's name");
  if (t.format == "csv" && !o.ids.empty())
    throw Error("--ids is for .npy and HDF5 matrices; a CSV's first column holds the frame ids (" + o.matrix + ")");
  if (!o.ids.empty() && !o.ids_dataset.empty()) throw Error("--ids and --ids-dataset: give one of them");

  const Manifest m = loadManifest(o.manifest);
  const FrameTable frames = m.frameTable(o.sequence);
  prov.inputs.push_back(inputRecord(o.manifest));

  FeatureRows rows;
  std::string ids_name = o.matrix;
  if (t.format == "h5") {
    prov.inputs.push_back(inputRecord(o.matrix));
    rows = readFeatureH5(o.matrix, o.dataset, o.ids_dataset);
    if (!o.ids_dataset.empty()) ids_name = o.matrix + ": " + o.ids_dataset;
  } else {
    const std::string bytes = readBytes(o.matrix, "matrix");
    prov.inputs.push_back(record(o.matrix, bytes));
    rows = t.format == "csv" ? parseFeatureCsv(bytes, o.matrix) : parseNpy(bytes, o.matrix);
  }
  if (!o.ids.empty()) {
    const std::string text = readBytes(o.ids, "ids");
    prov.inputs.push_back(record(o.ids, text));
    FeatureRows ids = parseIdList(text, o.ids);
    if (ids.ids.size() != rows.values.rows)
      fail(o.ids, std::to_string(ids.ids.size()) + " frame ids, but the matrix " + o.matrix + " has " +
                      std::to_string(rows.values.rows) + " rows");
    rows.ids = std::move(ids.ids);
    rows.lines = std::move(ids.lines);
    ids_name = o.ids;
  }
  t.ids_from = t.format == "csv" ? "csv" : !o.ids.empty() ? "ids file" : !o.ids_dataset.empty() ? "ids dataset"
                                                                                              : "manifest order";
  const std::string what = "sequence '" + o.sequence + "' of " + o.manifest;
  HistogramSet h;
  h.histograms = alignRows(rows.values, rows.ids, rows.lines, frames.id, ids_name, what);
  t.frames = h.histograms.rows;
  t.dim = h.histograms.cols;
  for (std::size_t i = 0; i < h.histograms.rows; ++i) {
    const float* r = h.histograms.row(i);
    bool zero = true;
    for (std::size_t c = 0; c < h.histograms.cols; ++c) {
      t.negative += r[c] < 0.0f;
      zero = zero && r[c] == 0.0f;
    }
    t.zero_rows += zero;
  }

  Json params = prov.params.is_object() ? prov.params : Json::object();
  params["sequence"] = o.sequence;
  params["format"] = t.format;
  params["feature"] = o.feature;
  params["ids"] = t.ids_from;
  if (!o.dataset.empty()) params["dataset"] = o.dataset;
  if (!o.ids_dataset.empty()) params["ids_dataset"] = o.ids_dataset;
  prov.params = params;
  h.prov = std::move(prov);
  h.sequence = o.sequence;
  h.classes = m.classes;
  h.frames = frames;
  h.encoding = kImportedEncoding;
  h.detector = "none";
  h.feature = o.feature;
  h.codebook = "";
  // what classify compares between the model's training frames and new ones
  // (with dim, encoding, feature and detector); localize cannot redo it
  h.recipe = Json{{"detector", "none"}, {"encoding", kImportedEncoding}, {"feature", o.feature}}.dump();
  h.descriptors.assign(t.frames, 1);
  writeHistograms(out, h);
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

}  // namespace semloc
