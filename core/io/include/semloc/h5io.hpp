#pragma once
// Thin, typed access to HDF5 for semloc artifacts. Writing goes to a
// temporary file next to the target that is renamed over it only by commit(),
// so a failed or interrupted stage never leaves a file Make would take for
// fresh. Object timestamps are off so identical content gives identical bytes.
//
// Every numeric dataset is chunked along its first dimension (rows), with
// HDF5's built-in shuffle + deflate filters and the Fletcher32 checksum (no
// plug-in needed by h5py, h5dump or HDFView), and extendible along rows so a
// stage can append frame after frame (H5RowWriter). Rows are buffered and
// written one whole chunk at a time: the bytes of a file depend only on the
// rows appended, never on how the caller batched them. A chunk whose checksum
// fails to verify is an error naming the file and dataset.
#include <H5Cpp.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "semloc/files.hpp"
#include "semloc/params.hpp"

namespace semloc {

class H5Group {
 public:
  H5Group(H5::Group g, std::string file, std::string path)
      : g_(std::move(g)), file_(std::move(file)), path_(std::move(path)) {}

  H5Group group(const std::string& name);              // create
  H5Group openGroup(const std::string& name) const;    // open, error if missing
  bool has(const std::string& name) const;

  // datasets: shape given by dims (product must equal data.size()); empty dims = 1-D
  void write(const std::string& name, const std::vector<float>& v, std::vector<hsize_t> dims = {});
  void write(const std::string& name, const std::vector<double>& v, std::vector<hsize_t> dims = {});
  void write(const std::string& name, const std::vector<std::int32_t>& v, std::vector<hsize_t> dims = {});
  void write(const std::string& name, const std::vector<std::int64_t>& v, std::vector<hsize_t> dims = {});
  void write(const std::string& name, const std::vector<std::uint32_t>& v, std::vector<hsize_t> dims = {});
  void write(const std::string& name, const std::vector<std::uint64_t>& v, std::vector<hsize_t> dims = {});
  void write(const std::string& name, const std::vector<std::string>& v);
  void writeString(const std::string& name, const std::string& s);  // scalar string dataset

  void read(const std::string& name, std::vector<float>& v, std::vector<hsize_t>* dims = nullptr) const;
  void read(const std::string& name, std::vector<double>& v, std::vector<hsize_t>* dims = nullptr) const;
  void read(const std::string& name, std::vector<std::int32_t>& v, std::vector<hsize_t>* dims = nullptr) const;
  void read(const std::string& name, std::vector<std::int64_t>& v, std::vector<hsize_t>* dims = nullptr) const;
  void read(const std::string& name, std::vector<std::uint32_t>& v, std::vector<hsize_t>* dims = nullptr) const;
  void read(const std::string& name, std::vector<std::uint64_t>& v, std::vector<hsize_t>* dims = nullptr) const;
  void read(const std::string& name, std::vector<std::string>& v) const;
  std::string readString(const std::string& name) const;
  std::vector<hsize_t> dims(const std::string& name) const;

  /// Rows [begin, end) of a numeric dataset (rank >= 1; a row is all the
  /// elements of one index of the first dimension), appended to `v` row-major.
  void readRows(const std::string& name, hsize_t begin, hsize_t end, std::vector<float>& v) const;
  void readRows(const std::string& name, hsize_t begin, hsize_t end, std::vector<std::int64_t>& v) const;
  void readRows(const std::string& name, hsize_t begin, hsize_t end, std::vector<std::int32_t>& v) const;

  // attributes on this group
  void attr(const std::string& name, const std::string& v);
  void attr(const std::string& name, const char* v) { attr(name, std::string(v)); }
  void attr(const std::string& name, std::int64_t v);
  void attr(const std::string& name, double v);
  bool hasAttr(const std::string& name) const;
  std::string attrString(const std::string& name) const;
  std::int64_t attrInt(const std::string& name) const;
  double attrDouble(const std::string& name) const;
  Json attrJson(const std::string& name) const { return Json::parse(attrString(name)); }

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  /// Error naming file and object: "<file>: <path>/<name>: <what>".
  [[noreturn]] void fail(const std::string& name, const std::string& what) const;

 private:
  friend class H5RowWriter;
  std::string child(const std::string& name) const;
  H5::Group g_;
  std::string file_, path_;
};

/// Rows of a chunked element type (float32, int32, int64, uint32, uint64).
enum class H5Elem { F32, F64, I32, I64, U32, U64 };

/// Rows of `row_elems` elements per chunk: about 512 KiB of uncompressed data,
/// at most `rows_hint` (the final row count when known, 0 when not).
hsize_t chunkRows(std::size_t row_bytes, hsize_t rows_hint = 0);

/// Chunks an H5RowWriter buffers and filters at once.
inline constexpr std::size_t kRowWriterBatch = 8;

/// A dataset of shape [rows, row_shape...] grown by appending rows, chunked
/// along the rows with shuffle + deflate + Fletcher32 (HDF5's own filters).
/// Buffers at most kRowWriterBatch chunks; a full batch is filtered in
/// parallel, each chunk exactly as HDF5's filter pipeline would (same
/// filters, same zlib level), and written in order with H5Dwrite_chunk, so
/// one frame's output does not wait on one core compressing it. The bytes
/// depend only on the rows, never on batching or threads. finish() writes the
/// rest and must be called before the file is committed (the destructor only
/// releases).
class H5RowWriter {
 public:
  H5RowWriter(H5Group& g, const std::string& name, H5Elem elem, std::vector<hsize_t> row_shape,
              hsize_t rows_hint = 0);
  ~H5RowWriter();
  H5RowWriter(const H5RowWriter&) = delete;
  H5RowWriter& operator=(const H5RowWriter&) = delete;
  void append(const void* data, std::size_t rows);  // `rows` rows of the dataset's element type
  template <class T>
  void append(const std::vector<T>& v) {
    if (v.size() % row_elems_ != 0) fail("internal: appended data is not whole rows");
    append(v.data(), v.size() / row_elems_);
  }
  void finish();
  hsize_t rows() const { return written_ + buffered_; }

 private:
  [[noreturn]] void fail(const std::string& what) const;
  void flushBatch();
  void writeFiltered(hsize_t nrows);  // through HDF5's pipeline (big-endian hosts)
  std::string file_, where_, name_;  // the file and the dataset's path, for messages
  H5::DataSet ds_;
  H5::PredType mem_;
  std::vector<hsize_t> row_shape_;
  std::size_t row_elems_ = 1, elem_size_ = 0;
  hsize_t chunk_ = 1, written_ = 0, buffered_ = 0, batch_rows_ = 1;
  std::vector<unsigned char> buf_;
  std::vector<std::vector<unsigned char>> filtered_;
  bool finished_ = false;
};

/// A new artifact. Until commit() the data lives in "<path>.tmp-<pid>";
/// the destructor removes the temporary file if commit() was not reached.
class H5Writer {
 public:
  explicit H5Writer(std::string path);
  ~H5Writer();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;
  H5Group& root() { return *root_; }
  void commit();

 private:
  std::string path_, tmp_;
  hid_t fid_ = -1;  // C handle: closed exactly once, whatever fails (a full disk)
  std::unique_ptr<H5Group> root_;
  bool committed_ = false;
};

/// True once a write to an HDF5 file failed in this process (a full disk, a
/// file size limit). HDF5's exit handler may then crash closing that file
/// again: a stage that saw it ends with _Exit after its message (StageCli).
bool hdf5WriteFailed();

class H5Reader {
 public:
  explicit H5Reader(std::string path);
  const H5Group& root() const { return *root_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::unique_ptr<H5::H5File> file_;
  std::unique_ptr<H5Group> root_;
};

}  // namespace semloc
