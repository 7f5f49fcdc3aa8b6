#pragma once
// Thin, typed access to HDF5 for semloc artifacts. Writing goes to a
// temporary file next to the target that is renamed over it only by commit(),
// so a failed or interrupted stage never leaves a file Make would take for
// fresh. Object timestamps are off so identical content gives identical bytes.
#include <H5Cpp.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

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
  std::string child(const std::string& name) const;
  H5::Group g_;
  std::string file_, path_;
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
  std::unique_ptr<H5::H5File> file_;
  std::unique_ptr<H5Group> root_;
  bool committed_ = false;
};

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

/// Write text to `path` atomically (temporary name, then rename).
void writeFileAtomic(const std::string& path, const std::string& content);

}  // namespace semloc
