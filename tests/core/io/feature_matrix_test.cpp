// The imported feature matrix readers (semloc/feature_matrix.hpp): CSV, .npy
// and id lists over good and bad text/bytes, HDF5 files of another tool, and
// matching rows to a sequence's frames, each error's text checked.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/feature_matrix.hpp"
#include "test_support.hpp"

using namespace semloc;

namespace {

using semloc::test::errorOf;

#define EXPECT_ERROR(expr, text)                                          \
  do {                                                                    \
    const std::string msg_ = errorOf([&] { (void)(expr); });              \
    EXPECT_NE(msg_.find(text), std::string::npos) << "message: " << msg_; \
  } while (0)

/// A .npy file's bytes: header dict `dict`, padded as numpy pads it, then `data`.
std::string npy(const std::string& dict, const std::string& data, int major = 1) {
  const std::size_t pre = major == 1 ? 10 : 12;
  std::string h = dict;
  while ((pre + h.size() + 1) % 64 != 0) h += ' ';
  h += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(major);
  out += '\0';
  const std::size_t n = h.size();
  out += static_cast<char>(n & 0xff);
  out += static_cast<char>((n >> 8) & 0xff);
  if (major > 1) {
    out += static_cast<char>((n >> 16) & 0xff);
    out += static_cast<char>((n >> 24) & 0xff);
  }
  return out + h + data;
}

template <class T>
std::string bytesOf(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

std::string dict(const std::string& descr, bool fortran, const std::string& shape) {
  return "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") + ", 'shape': " + shape +
         ", }";
}

std::vector<float> values(const FeatureRows& r) { return r.values.data; }

}  // namespace

// ------------------------------------------------------------------ CSV
TEST(FeatureCsv, ReadsIdsAndValuesWithOrWithoutHeader) {
  for (const std::string header : {"", "frame,f0,f1,f2\n", ",0,1,2\n", "\"id\" , a , b , c\r\n"}) {
    SCOPED_TRACE(header);
    const auto r = parseFeatureCsv(header + "a,1,2.5,-3e-2\r\n\n  \"b c\" , +4 ,5,6\n", "x.csv");
    ASSERT_EQ(r.values.rows, 2u);
    ASSERT_EQ(r.values.cols, 3u);
    EXPECT_EQ(r.ids, (std::vector<std::string>{"a", "b c"}));
    EXPECT_EQ(values(r), (std::vector<float>{1.f, 2.5f, -0.03f, 4.f, 5.f, 6.f}));
    const std::size_t first = header.empty() ? 1 : 2;
    EXPECT_EQ(r.lines, (std::vector<std::size_t>{first, first + 2}));
  }
  const auto one = parseFeatureCsv("only,7", "x.csv");  // no trailing newline, one value
  EXPECT_EQ(one.values.cols, 1u);
  EXPECT_EQ(values(one), std::vector<float>{7.f});
  // float64 text rounds to float32
  EXPECT_EQ(parseFeatureCsv("a,0.1000000000000000055511151231257827\n", "x.csv").values.data[0], 0.1f);
}

TEST(FeatureCsv, RefusesBadRowsNamingFileLineAndField) {
  EXPECT_ERROR(parseFeatureCsv("", "x.csv"), "x.csv: no rows (empty file)");
  EXPECT_ERROR(parseFeatureCsv("\n \n", "x.csv"), "x.csv: no rows (empty file)");
  EXPECT_ERROR(parseFeatureCsv("id,f0\n", "x.csv"), "x.csv: no rows (only a header line)");
  EXPECT_ERROR(parseFeatureCsv("a,1\nb\n", "x.csv"), "x.csv: line 2: a row needs a frame id and at least one value");
  EXPECT_ERROR(parseFeatureCsv("a 1 2\n", "x.csv"), "x.csv: line 1: a row needs a frame id");
  EXPECT_ERROR(parseFeatureCsv("a,1,2\nb,1\n", "x.csv"),
               "x.csv: line 2: 2 fields, but line 1 has 3 (every row: the frame id, then 2 values)");
  EXPECT_ERROR(parseFeatureCsv("id,f0,f1\na,1,2,3\n", "x.csv"), "x.csv: line 2: 4 fields, but line 1 has 3");
  EXPECT_ERROR(parseFeatureCsv("a,1,2\nb,1,x\n", "x.csv"), "x.csv: line 2, field 3: 'x' is not a number");
  EXPECT_ERROR(parseFeatureCsv("a,1,2\nb,1,\n", "x.csv"), "x.csv: line 2, field 3: empty value");
  EXPECT_ERROR(parseFeatureCsv("a,1,2\nb,1,2,\n", "x.csv"), "x.csv: line 2: 4 fields, but line 1 has 3");
  EXPECT_ERROR(parseFeatureCsv("a,1,2\nb,1,nan\n", "x.csv"), "x.csv: line 2, field 3: value 'nan' is not finite");
  EXPECT_ERROR(parseFeatureCsv("a,1,2\nb,-inf,1\n", "x.csv"), "x.csv: line 2, field 2: value '-inf' is not finite");
  EXPECT_ERROR(parseFeatureCsv("a,1e39\n", "x.csv"), "x.csv: line 1, field 2: value '1e39' is beyond float32's range");
  EXPECT_ERROR(parseFeatureCsv("a,1e999\n", "x.csv"), "value '1e999' is beyond float32's range");
  EXPECT_ERROR(parseFeatureCsv("a,1\n,2\n", "x.csv"), "x.csv: line 2: empty frame id");
  EXPECT_ERROR(parseFeatureCsv("a,1\n\"\",2\n", "x.csv"), "x.csv: line 2: empty frame id");
  EXPECT_ERROR(parseFeatureCsv("a,1\nb,+-1\n", "x.csv"), "line 2, field 2: '+-1' is not a number");
  EXPECT_ERROR(parseFeatureCsv("a,1\nb,0x10\n", "x.csv"), "'0x10' is not a number");
  EXPECT_ERROR(parseFeatureCsv("a,1\nb,1;2\n", "x.csv"), "'1;2' is not a number");
  // a first line with numbers and other fields is neither a header nor a row
  EXPECT_ERROR(parseFeatureCsv("a,1,b\nc,1,2\n", "x.csv"),
               "x.csv: line 1: field 3 'b' is not a number (a header line has no numbers after its first field)");
}

// ------------------------------------------------------------------ npy
TEST(Npy, ReadsFloat32AndFloat64InCAndFortranOrderAllVersions) {
  const std::vector<float> f = {1, 2, 3, 4, 5, 6};  // 2 x 3
  const std::vector<double> d = {1, 2, 3, 4, 5, 6};
  for (int major : {1, 2, 3}) {
    SCOPED_TRACE(major);
    auto c32 = parseNpy(npy(dict("<f4", false, "(2, 3)"), bytesOf(f), major), "x.npy");
    EXPECT_EQ(c32.values.rows, 2u);
    EXPECT_EQ(c32.values.cols, 3u);
    EXPECT_TRUE(c32.ids.empty());
    EXPECT_EQ(values(c32), f);
    EXPECT_EQ(values(parseNpy(npy(dict("<f8", false, "(2, 3)"), bytesOf(d), major), "x.npy")), f);
    // Fortran order: the same bytes are the columns; a(r, c) = data[c * rows + r]
    auto f64 = parseNpy(npy(dict("<f8", true, "(2, 3)"), bytesOf(d), major), "x.npy");
    EXPECT_EQ(values(f64), (std::vector<float>{1, 3, 5, 2, 4, 6}));
  }
  // key order, double quotes, no trailing comma, no padding, a 1 x 1 matrix
  std::string h = "{\"shape\":(1,1),\"fortran_order\":False,\"descr\":\"<f4\"}";
  std::string raw = std::string("\x93NUMPY\x01\x00", 8) + static_cast<char>(h.size()) + '\0' + h +
                    bytesOf(std::vector<float>{7});
  EXPECT_EQ(values(parseNpy(raw, "x.npy")), std::vector<float>{7});
}

TEST(Npy, RefusesEverythingElseSayingWhat) {
  const std::string six = bytesOf(std::vector<double>{1, 2, 3, 4, 5, 6});
  EXPECT_ERROR(parseNpy("", "x.npy"), "x.npy: not a .npy file (it does not start with \\x93NUMPY)");
  EXPECT_ERROR(parseNpy("PK\x03\x04 a zip, np.savez", "x.npy"), "not a .npy file");
  std::string v4 = npy(dict("<f8", false, "(2, 3)"), six);
  v4[6] = 4;
  EXPECT_ERROR(parseNpy(v4, "x.npy"), "x.npy: .npy format version 4.0: this reader takes 1.0, 2.0 and 3.0");
  std::string v11 = npy(dict("<f8", false, "(2, 3)"), six);
  v11[7] = 1;
  EXPECT_ERROR(parseNpy(v11, "x.npy"), ".npy format version 1.1");
  std::string long_header = npy(dict("<f8", false, "(2, 3)"), "");
  long_header[9] = '\x7f';
  EXPECT_ERROR(parseNpy(long_header, "x.npy"), "bytes runs past the end of the file (128 bytes)");
  EXPECT_ERROR(parseNpy(npy(dict(">f8", false, "(2, 3)"), six), "x.npy"),
               "x.npy: big-endian data (descr '>f8'): save it little-endian");
  EXPECT_ERROR(parseNpy(npy(dict("<i8", false, "(2, 3)"), six), "x.npy"),
               "x.npy: element type '<i8': this reader takes '<f4' (float32) and '<f8' (float64)");
  EXPECT_ERROR(parseNpy(npy(dict("|O", false, "(2, 3)"), six), "x.npy"), "element type '|O'");
  EXPECT_ERROR(parseNpy(npy(dict("<f2", false, "(2, 3)"), six), "x.npy"), "element type '<f2'");
  EXPECT_ERROR(parseNpy(npy("{'descr': [('a', '<f8')], 'fortran_order': False, 'shape': (2,), }", six), "x.npy"),
               "descr is not a string (a structured or record array is not a feature matrix)");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "(6,)"), six), "x.npy"),
               "x.npy: shape (6,) has 1 dimensions; a feature matrix is 2-D (frames x dimension)");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "(1, 2, 3)"), six), "x.npy"), "shape (1, 2, 3) has 3 dimensions");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "()"), six), "x.npy"), "shape () has 0 dimensions");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "(6, 0)"), ""), "x.npy"),
               "x.npy: dimension 0 (shape (6, 0)): a frame needs at least one value");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "(0, 3)"), ""), "x.npy"), "x.npy: no rows (shape (0, 3))");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "(2, 3)"), six + "x"), "x.npy"),
               "x.npy: data holds 49 bytes, but shape (2, 3) of <f8 needs 48");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "(2, 3)"), six.substr(8)), "x.npy"), "data holds 40 bytes");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "(4611686018427387904, 4)"), six), "x.npy"), "shape entry too large");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "(1125899906842624, 1125899906842624)"), six), "x.npy"),
               "data holds 48 bytes, but shape (1125899906842624, 1125899906842624) of <f8 needs more");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "(2, -3)"), six), "x.npy"),
               "shape must be a tuple of non-negative integers");
  EXPECT_ERROR(parseNpy(npy("{'descr': '<f8', 'fortran_order': 0, 'shape': (2, 3), }", six), "x.npy"),
               "fortran_order must be True or False");
  EXPECT_ERROR(parseNpy(npy("{'descr': '<f8', 'shape': (2, 3), }", six), "x.npy"), "header lacks fortran_order");
  EXPECT_ERROR(parseNpy(npy("{'descr': '<f8', 'descr': '<f8', 'fortran_order': False, 'shape': (2, 3)}", six),
                        "x.npy"),
               "key 'descr' given twice");
  EXPECT_ERROR(parseNpy(npy("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), 'x': 1}", six), "x.npy"),
               "unknown header key 'x'");
  EXPECT_ERROR(parseNpy(npy("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3)} junk", six), "x.npy"),
               "bytes after the header dict's '}'");
  EXPECT_ERROR(parseNpy(npy("{'descr': '<f8' 'fortran_order': False}", six), "x.npy"), "expected ',' or '}'");
  EXPECT_ERROR(parseNpy(npy("{'descr: '<f8'}", six), "x.npy"), "x.npy: .npy header:");
  // values: finite and within float32
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "(2, 3)"), bytesOf(std::vector<double>{1, 2, 3, 4, nan, 6})), "x.npy"),
               "x.npy: row 1, column 1 (0-based): value nan is not finite");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", true, "(2, 3)"), bytesOf(std::vector<double>{1, 2, 3, 4, nan, 6})), "x.npy"),
               "x.npy: row 0, column 2 (0-based): value nan is not finite");
  EXPECT_ERROR(parseNpy(npy(dict("<f4", false, "(1, 2)"), bytesOf(std::vector<float>{1, -INFINITY})), "x.npy"),
               "row 0, column 1 (0-based): value -inf is not finite");
  EXPECT_ERROR(parseNpy(npy(dict("<f8", false, "(1, 1)"), bytesOf(std::vector<double>{1e300})), "x.npy"),
               "row 0, column 0 (0-based): value 1e+300 is beyond float32's range");
}

// ------------------------------------------------------------------ ids
TEST(IdList, OneIdPerLine) {
  const auto r = parseIdList("a\r\n\n  b c \nd", "ids.txt");
  EXPECT_EQ(r.ids, (std::vector<std::string>{"a", "b c", "d"}));
  EXPECT_EQ(r.lines, (std::vector<std::size_t>{1, 3, 4}));
  EXPECT_ERROR(parseIdList("\n  \n", "ids.txt"), "ids.txt: no frame ids (one per line)");
}

// ------------------------------------------------------------------ matching
TEST(AlignRows, PutsRowsInFrameOrderAndNamesEveryMismatch) {
  Matrix v;
  v.rows = 3;
  v.cols = 2;
  v.data = {1, 1, 2, 2, 3, 3};
  const std::vector<std::string> frames = {"f2", "f0", "f1"};
  const Matrix m = alignRows(v, {"f0", "f1", "f2"}, {2, 3, 4}, frames, "x.csv", "sequence 's' of m.json");
  EXPECT_EQ(m.data, (std::vector<float>{3, 3, 1, 1, 2, 2}));
  // no ids: manifest order, the counts must agree
  EXPECT_EQ(alignRows(v, {}, {}, frames, "x.npy", "s").data, v.data);
  EXPECT_ERROR(alignRows(v, {}, {}, {"a", "b"}, "x.npy", "sequence 's' of m.json"),
               "x.npy: 3 rows, but sequence 's' of m.json has 2 frames (without frame ids the rows are taken in "
               "manifest order: give the ids)");
  EXPECT_ERROR(alignRows(v, {"f0", "f1"}, {}, frames, "ids.txt", "s"), "ids.txt: 2 frame ids for a matrix of 3 rows");
  EXPECT_ERROR(alignRows(v, {"f0", "f1", "f1"}, {2, 3, 7}, frames, "x.csv", "sequence 's' of m.json"),
               "x.csv: frame ids do not match sequence 's' of m.json: 1 missing frame(s) with no row: 'f2'; 1 "
               "duplicate id(s): 'f1' (line 3 and line 7)");
  EXPECT_ERROR(alignRows(v, {"f0", "zz", "f2"}, {}, frames, "x.h5: ids", "s"),
               "x.h5: ids: frame ids do not match s: 1 missing frame(s) with no row: 'f1'; 1 unknown id(s), not "
               "frames of it: 'zz' (row 1)");
  // long lists are cut at five
  Matrix big;
  big.rows = 8;
  big.cols = 1;
  big.data.assign(8, 0.f);
  EXPECT_ERROR(alignRows(big, {"u0", "u1", "u2", "u3", "u4", "u5", "u6", "u7"}, {}, {"f"}, "x", "s"),
               "8 unknown id(s), not frames of it: 'u0' (row 0), 'u1' (row 1), 'u2' (row 2), 'u3' (row 3), 'u4' "
               "(row 4) and 3 more");
}

// ------------------------------------------------------------------ HDF5
TEST(FeatureH5, ReadsAnotherToolsFileAndRefusesWhatItCannot) {
  semloc::test::TempDir d("feath5");
  const std::string path = d / "emb.h5";
  {
    H5::H5File f(path, H5F_ACC_TRUNC);
    H5::Group g = f.createGroup("cnn");
    const hsize_t dims[2] = {3, 2};
    const std::vector<double> x = {1, 2, 3, 4, 5, 6};
    g.createDataSet("emb", H5::PredType::IEEE_F64LE, H5::DataSpace(2, dims))
        .write(x.data(), H5::PredType::NATIVE_DOUBLE);
    const std::vector<std::int32_t> n = {1, 2, 3, 4, 5, 6};
    f.createDataSet("counts", H5::PredType::STD_I32LE, H5::DataSpace(2, dims))
        .write(n.data(), H5::PredType::NATIVE_INT32);
    const hsize_t three[1] = {3}, six[1] = {6};
    f.createDataSet("flat", H5::PredType::IEEE_F32LE, H5::DataSpace(1, six))
        .write(std::vector<float>(6, 1.f).data(), H5::PredType::NATIVE_FLOAT);
    H5::StrType fixed(H5::PredType::C_S1, 4);
    const char ids[] = "f0\0\0f1\0\0f2\0\0";
    f.createDataSet("ids", fixed, H5::DataSpace(1, three)).write(ids, fixed);
    H5::StrType vlen(H5::PredType::C_S1, H5T_VARIABLE);
    const char* vids[] = {"f0", "f1", "f2"};
    f.createDataSet("vids", vlen, H5::DataSpace(1, three)).write(vids, vlen);
    const std::vector<double> bad = {1, 2, 3, NAN, 5, 6};
    f.createDataSet("bad", H5::PredType::IEEE_F64LE, H5::DataSpace(2, dims))
        .write(bad.data(), H5::PredType::NATIVE_DOUBLE);
  }
  auto r = readFeatureH5(path, "cnn/emb", "ids");
  EXPECT_EQ(values(r), (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(r.ids, (std::vector<std::string>{"f0", "f1", "f2"}));
  EXPECT_TRUE(r.lines.empty());
  EXPECT_EQ(values(readFeatureH5(path, "/counts", "")), (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_TRUE(readFeatureH5(path, "/counts", "").ids.empty());
  EXPECT_ERROR(readFeatureH5(path, "nope", ""), path + ": no dataset 'nope' (at the top level: ");
  EXPECT_ERROR(readFeatureH5(path, "flat", ""), path + ": flat: 1 dimensions; a feature matrix is 2-D");
  EXPECT_ERROR(readFeatureH5(path, "ids", ""), path + ": ids: not a numeric dataset");
  EXPECT_ERROR(readFeatureH5(path, "bad", ""), path + ": bad: row 1, column 1 (0-based): value nan is not finite");
  EXPECT_ERROR(readFeatureH5(path, "counts", "vids"), path + ": vids: variable-length strings");
  EXPECT_ERROR(readFeatureH5(path, "counts", "counts"), path + ": counts: frame ids must be strings");
  EXPECT_ERROR(readFeatureH5(path, "counts", "none"), path + ": no dataset 'none' (frame ids)");
  EXPECT_ERROR(readFeatureH5(d / "missing.h5", "x", ""), "missing.h5: no such file");
  semloc::test::writeText(d / "text.h5", "not hdf5\n");
  EXPECT_ERROR(readFeatureH5(d / "text.h5", "x", ""), "text.h5: not an HDF5 file");
}
