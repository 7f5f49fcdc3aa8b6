// H5RowWriter: a chunked dataset grown by appending rows, filtered one batch
// of chunks at a time in parallel and written in order.
#include <hdf5.h>

#include <algorithm>
#include <bit>
#include <cstring>

#include "h5_internal.hpp"
#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/parallel.hpp"

namespace semloc {

using namespace h5detail;

H5RowWriter::H5RowWriter(H5Group& g, const std::string& name, H5Elem elem, std::vector<hsize_t> row_shape,
                         hsize_t rows_hint)
    : file_(g.file()), where_(g.child(name)), name_(name), mem_(memOf(elem)), row_shape_(std::move(row_shape)) {
  quietHdf5Thread();
  for (auto d : row_shape_) row_elems_ *= d;
  if (row_elems_ == 0) fail("internal: a row must hold at least one element");
  elem_size_ = mem_.getSize();
  chunk_ = chunkRows(row_elems_ * elem_size_, rows_hint);
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{chunk_};
  for (auto d : row_shape_) {
    dims.push_back(d);
    maxdims.push_back(d);
    chunk.push_back(d);
  }
  try {
    H5::DSetCreatPropList p = datasetProps();
    p.setChunk(static_cast<int>(chunk.size()), chunk.data());
    p.setShuffle();
    p.setDeflate(kDeflateLevel);
    p.setFletcher32();
    H5::DataSpace space(static_cast<int>(dims.size()), dims.data(), maxdims.data());
    ds_ = g.g_.createDataSet(name, fileOf(elem), space, p);
  } catch (const H5::Exception& e) {
    fail("cannot create dataset (" + e.getDetailMsg() + ")");
  }
  batch_rows_ = chunk_ * kRowWriterBatch;
  buf_.resize(batch_rows_ * row_elems_ * elem_size_);
}

H5RowWriter::~H5RowWriter() = default;

void H5RowWriter::fail(const std::string& what) const { semloc::fail(file_, where_ + ": " + what); }

void H5RowWriter::append(const void* data, std::size_t rows) {
  if (finished_) fail("internal: append after finish");
  const auto* src = static_cast<const unsigned char*>(data);
  const std::size_t row_bytes = row_elems_ * elem_size_;
  while (rows > 0) {
    const hsize_t take = std::min<hsize_t>(rows, batch_rows_ - buffered_);
    std::memcpy(buf_.data() + buffered_ * row_bytes, src, take * row_bytes);
    buffered_ += take;
    src += take * row_bytes;
    rows -= take;
    if (buffered_ == batch_rows_) flushBatch();
  }
}

void H5RowWriter::writeFiltered(hsize_t nrows) {
  std::vector<hsize_t> size{written_ + nrows}, start{written_}, count{nrows};
  for (auto d : row_shape_) {
    size.push_back(d);
    start.push_back(0);
    count.push_back(d);
  }
  ds_.extend(size.data());
  H5::DataSpace fsp = ds_.getSpace();
  fsp.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
  H5::DataSpace msp(static_cast<int>(count.size()), count.data());
  ds_.write(buf_.data(), mem_, msp, fsp);
}

void H5RowWriter::flushBatch() {
  const hsize_t nrows = buffered_;
  if (nrows == 0) return;
  const std::size_t chunk_bytes = chunk_ * row_elems_ * elem_size_;
  const std::size_t nchunks = (nrows + chunk_ - 1) / chunk_;
  quietHdf5Thread();
  try {
    if constexpr (std::endian::native != std::endian::little) {
      writeFiltered(nrows);  // the file types are little-endian: let HDF5 convert
    } else {
      // an edge chunk is stored whole, the rows past the end as the fill value (0)
      std::memset(buf_.data() + nrows * row_elems_ * elem_size_, 0, nchunks * chunk_bytes - nrows * row_elems_ * elem_size_);
      filtered_.resize(nchunks);
      parallelFor(nchunks, [&](std::size_t c) {
        filtered_[c] = filterChunk(buf_.data() + c * chunk_bytes, chunk_bytes, elem_size_);
      });
      std::vector<hsize_t> size{written_ + nrows}, offset{0};
      for (auto d : row_shape_) {
        size.push_back(d);
        offset.push_back(0);
      }
      ds_.extend(size.data());
      for (std::size_t c = 0; c < nchunks; ++c) {
        if (filtered_[c].empty()) fail("cannot compress a chunk (zlib)");
        offset[0] = written_ + c * chunk_;
        if (H5Dwrite_chunk(ds_.getId(), H5P_DEFAULT, 0, offset.data(), filtered_[c].size(), filtered_[c].data()) < 0)
          fail("cannot write dataset (disk full?)");
      }
    }
  } catch (const H5::Exception& e) {
    fail("cannot write dataset (disk full? " + e.getDetailMsg() + ")");
  }
  written_ += nrows;
  buffered_ = 0;
}

void H5RowWriter::finish() {
  if (finished_) return;
  quietHdf5Thread();
  flushBatch();
  finished_ = true;
  try {
    ds_.close();
  } catch (const H5::Exception& e) {
    fail("cannot write dataset (disk full? " + e.getDetailMsg() + ")");
  }
}

}  // namespace semloc
