// checkPcd / checkPcdBytes: PCD files whose header lies about their body, in
// each encoding, must be refused (before PCL 1.13 reads them: it crashes on
// some and makes up points on others) with an error naming the file and the
// cause; the real Kinect frames must load as before.
#include "semloc/pcd_check.hpp"

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>

#include <chrono>
#include <cstring>
#include <regex>

#include "semloc/cloud.hpp"
#include "semloc/error.hpp"
#include "test_support.hpp"

using namespace semloc;
using semloc::test::TempDir;

namespace {

// An 8x6 crop of a real Kinect frame (NaNs included), written by PCL in `encoding`.
std::string smallPcd(const std::string& encoding, const std::string& frame = "five_people.pcd", int w = 8,
                     int h = 6) {
  const FrameCloud f = loadFrame(test::kinectDir() + "/" + frame);
  Cloud c;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) c.push_back(f.cloud->at(x * (640 / w) + 40, y * (480 / h) + 40));
  c.width = w;
  c.height = h;
  c.is_dense = false;
  TempDir d("pcd");
  pcl::PCDWriter wr;
  const std::string p = d / "c.pcd";
  if (encoding == "ascii") wr.writeASCII(p, c);
  if (encoding == "binary") wr.writeBinary(p, c);
  if (encoding == "binary_compressed") wr.writeBinaryCompressed(p, c);
  return test::readText(p);
}

std::string setHeader(std::string pcd, const std::string& key, const std::string& value) {
  std::regex re("(^|\n)" + key + " [^\n]*");
  return std::regex_replace(pcd, re, "$1" + key + " " + value, std::regex_constants::format_first_only);
}

std::size_t bodyStart(const std::string& pcd) { return pcd.find('\n', pcd.find("\nDATA ") + 1) + 1; }

// The error checkPcdBytes gives (also through loadFrame on a file: same text).
std::string errorOf(const std::string& bytes) {
  try {
    checkPcdBytes(bytes, "x.pcd");
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("x.pcd: ", 0), 0u) << "must name the file: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
    // and loadFrame refuses the same file, with the same cause, without PCL seeing it
    TempDir d("pcd");
    test::writeText(d / "x.pcd", bytes);
    try {
      loadFrame(d / "x.pcd");
      ADD_FAILURE() << "loadFrame accepted what checkPcdBytes refused: " << msg;
    } catch (const Error& e2) {
      EXPECT_EQ(std::string(e2.what()), (d / "x.pcd") + msg.substr(5));
    }
    return msg;
  }
  ADD_FAILURE() << "accepted";
  return "";
}

#define EXPECT_HAS(s, what) EXPECT_NE((s).find(what), std::string::npos) << (s)

}  // namespace

TEST(PcdCheck, SmallFilesOfEveryEncodingPass) {
  for (const char* enc : {"ascii", "binary", "binary_compressed"}) {
    const std::string pcd = smallPcd(enc);
    const PcdInfo h = checkPcdBytes(pcd, "x.pcd");
    EXPECT_EQ(h.points, 48u) << enc;
    EXPECT_EQ(h.data, enc);
    EXPECT_EQ(h.width, 8u);
    EXPECT_EQ(h.height, 6u);
  }
}

// ---- ascii: PCL 1.13 returns success for a line with too few or too many
// values (the point stays all zeros: a point that is not in the file) and for
// more lines than promised (the rest is dropped); fewer lines is its error.
TEST(PcdCheck, AsciiFewerLinesThanPromised) {
  const std::string e = errorOf(setHeader(setHeader(smallPcd("ascii"), "HEIGHT", "8"), "POINTS", "64"));
  EXPECT_HAS(e, "header promises 64 points (WIDTH 8 x HEIGHT 8) but the ascii data holds 48 lines");
}

TEST(PcdCheck, AsciiMoreLinesThanPromised) {
  const std::string e = errorOf(setHeader(setHeader(smallPcd("ascii"), "HEIGHT", "5"), "POINTS", "40"));
  EXPECT_HAS(e, "header promises 40 points (WIDTH 8 x HEIGHT 5) but the ascii data has more lines");
}

TEST(PcdCheck, AsciiLineWithTooFewOrTooManyValues) {
  std::string pcd = smallPcd("ascii");
  const std::size_t b = bodyStart(pcd), eol = pcd.find('\n', b);
  EXPECT_HAS(errorOf(pcd.substr(0, b) + "1 2 3" + pcd.substr(eol)), "ascii data line 12 (point 1) has 3 values");
  EXPECT_HAS(errorOf(pcd.substr(0, b) + "1 2 3 4 5" + pcd.substr(eol)), "has 5 values, the header's FIELDS/COUNT need 4");
  EXPECT_HAS(errorOf(pcd.substr(0, b) + "1 2 3 4\n\t \n" + pcd.substr(eol + 1)), "ascii data line 13 (point 2) has 0 values");
}

TEST(PcdCheck, AsciiValueThatIsNotANumber) {
  std::string pcd = smallPcd("ascii");
  const std::size_t b = bodyStart(pcd), eol = pcd.find('\n', b);
  EXPECT_HAS(errorOf(pcd.substr(0, b) + "1 2 zz 4" + pcd.substr(eol)), "'zz' is not a valid value of field 'z'");
  EXPECT_HAS(errorOf(pcd.substr(0, b) + "1 2 3 -4" + pcd.substr(eol)), "'-4' is not a valid value of field 'rgba'");
}

// ---- binary: PCL refuses a file shorter than promised, but reads the page
// padding its own writer leaves after the data as points: more bytes than
// promised must stay accepted, fewer must not.
TEST(PcdCheck, BinaryHeaderPromisesMorePointsThanTheData) {
  std::string pcd = smallPcd("binary");
  pcd.resize(bodyStart(pcd) + 48 * 16);  // no page padding
  const std::string e = errorOf(setHeader(setHeader(setHeader(pcd, "WIDTH", "640"), "HEIGHT", "480"), "POINTS", "307200"));
  EXPECT_HAS(e, "header promises 307200 points (WIDTH 640 x HEIGHT 480) of 16 bytes = 4915200 bytes but the binary data holds 768 bytes (48 points)");
}

TEST(PcdCheck, BinaryTruncated) {
  std::string pcd = smallPcd("binary");
  pcd.resize(bodyStart(pcd) + 47 * 16 + 5);
  EXPECT_HAS(errorOf(pcd), "header promises 48 points (WIDTH 8 x HEIGHT 6) of 16 bytes = 768 bytes but the binary data holds 757 bytes (47 points)");
}

// ---- binary_compressed: a header promising more points than the data's
// uncompressed size crashes PCL 1.13 (it reads past its buffer: SIGSEGV).
TEST(PcdCheck, CompressedHeaderPromisesMorePointsThanTheData) {
  const std::string pcd = smallPcd("binary_compressed");
  const std::string e = errorOf(setHeader(setHeader(setHeader(pcd, "WIDTH", "640"), "HEIGHT", "480"), "POINTS", "307200"));
  EXPECT_HAS(e, "header promises 307200 points (WIDTH 640 x HEIGHT 480) of 16 bytes = 4915200 bytes but the binary_compressed data says it holds 768 bytes uncompressed (48 points)");
}

TEST(PcdCheck, CompressedSizesThatLie) {
  const std::string pcd = smallPcd("binary_compressed");
  const std::size_t b = bodyStart(pcd);
  std::uint32_t csize = 0, usize = 0;
  std::memcpy(&csize, pcd.data() + b, 4);
  std::memcpy(&usize, pcd.data() + b + 4, 4);
  ASSERT_EQ(usize, 768u);
  auto with = [&](std::uint32_t c, std::uint32_t u) {
    std::string s = pcd;
    std::memcpy(s.data() + b, &c, 4);
    std::memcpy(s.data() + b + 4, &u, 4);
    return s;
  };
  EXPECT_HAS(errorOf(with(csize, 2 * usize)), "says it holds 1536 bytes uncompressed");
  EXPECT_HAS(errorOf(with(csize + 100000, usize)), "compressed bytes but the file has");
  EXPECT_HAS(errorOf(pcd.substr(0, b + 8 + csize / 2)), "(truncated?)");
  std::string corrupt = pcd;
  for (std::size_t i = b + 8; i < b + 8 + csize; i += 7) corrupt[i] = char(0xff);
  EXPECT_HAS(errorOf(corrupt), "does not decompress to the 768 bytes it says it holds");
  EXPECT_HAS(errorOf(pcd.substr(0, b + 5)), "too short for its two sizes");
}

// ---- the header itself
TEST(PcdCheck, HeaderNumbersAndLists) {
  const std::string pcd = smallPcd("binary");
  EXPECT_HAS(errorOf(setHeader(pcd, "WIDTH", std::string(300, '9'))), "WIDTH '" + std::string(24, '9') + "... (300 characters)' is too large");
  EXPECT_HAS(errorOf(setHeader(pcd, "WIDTH", "4294967304")), "WIDTH '4294967304' is too large (at most 2147483647)");
  EXPECT_HAS(errorOf(setHeader(pcd, "HEIGHT", "-6")), "HEIGHT '-6' is not a plain decimal number");
  EXPECT_HAS(errorOf(setHeader(pcd, "POINTS", "0x30")), "POINTS '0x30' is not a plain decimal number");
  EXPECT_HAS(errorOf(setHeader(pcd, "POINTS", "40")), "header's POINTS 40 is not WIDTH 8 x HEIGHT 6");
  EXPECT_HAS(errorOf(setHeader(setHeader(setHeader(pcd, "WIDTH", "65536"), "HEIGHT", "65536"), "POINTS", "4294967296")),
             "POINTS '4294967296' is too large");
  EXPECT_HAS(errorOf(setHeader(pcd, "SIZE", "4 4 4")), "SIZE has 3 values, FIELDS has 4 fields");
  EXPECT_HAS(errorOf(setHeader(pcd, "SIZE", "4 4 3 4")), "SIZE of field 'z' is '3' (must be 1, 2, 4 or 8)");
  EXPECT_HAS(errorOf(setHeader(pcd, "TYPE", "F F F U U")), "TYPE has 5 values, FIELDS has 4 fields");
  EXPECT_HAS(errorOf(setHeader(pcd, "TYPE", "F F X U")), "TYPE of field 'z' is 'X' (must be I, U or F)");
  EXPECT_HAS(errorOf(setHeader(setHeader(pcd, "SIZE", "4 4 4 2"), "TYPE", "F F F F")), "field 'rgba' is TYPE F with SIZE 2");
  EXPECT_HAS(errorOf(setHeader(pcd, "COUNT", "1 1 1 4 1")), "COUNT has 5 values, FIELDS has 4 fields");
  EXPECT_HAS(errorOf(setHeader(pcd, "COUNT", "1 0 1 1")), "COUNT of field 'y' is '0'");
  EXPECT_HAS(errorOf(setHeader(pcd, "VIEWPOINT", "0 0 0 1 0 0")), "VIEWPOINT has 6 values, not 7");
  EXPECT_HAS(errorOf(setHeader(pcd, "VIEWPOINT", "0 0 0 1 0 0 x")), "VIEWPOINT value 'x' is not a finite number");
  EXPECT_HAS(errorOf(setHeader(pcd, "DATA", "binary_lzma")), "DATA must be ascii, binary or binary_compressed, not 'binary_lzma'");
}

TEST(PcdCheck, HeaderKeywordsAndOrder) {
  const std::string pcd = smallPcd("binary");
  const std::size_t sz = pcd.find("SIZE "), ty = pcd.find("TYPE "), co = pcd.find("COUNT ");
  // SIZE and TYPE swapped
  std::string swapped = pcd.substr(0, sz) + pcd.substr(ty, co - ty) + pcd.substr(sz, ty - sz) + pcd.substr(co);
  EXPECT_HAS(errorOf(swapped), "header line 4: TYPE before SIZE (missing SIZE)");
  // VIEWPOINT after POINTS
  const std::size_t v = pcd.find("VIEWPOINT"), ve = pcd.find('\n', v) + 1, d = pcd.find("DATA ");
  std::string late = pcd.substr(0, v) + pcd.substr(ve, d - ve) + pcd.substr(v, ve - v) + pcd.substr(d);
  EXPECT_HAS(errorOf(late), "header line 10: VIEWPOINT after POINTS (PCD header order: VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA)");
  EXPECT_HAS(errorOf(pcd.substr(0, ty) + pcd.substr(co)), "COUNT before TYPE (missing TYPE)");
  EXPECT_HAS(errorOf(pcd.substr(0, co) + "COUNT 1 1 1 1\n" + pcd.substr(co)), "COUNT given twice");
  EXPECT_HAS(errorOf(pcd.substr(0, co) + "COLOUR 1\n" + pcd.substr(co)), "unknown PCD header keyword 'COLOUR'");
  EXPECT_HAS(errorOf("hello world\n"), "not a PCD file");
  EXPECT_HAS(errorOf(pcd.substr(0, pcd.find("DATA "))), "PCD header has no DATA line");
  EXPECT_HAS(errorOf(std::string(1000, '\0')), "not a PCD file");
  // optional keywords may be left out; comments and blank lines are fine
  const std::size_t vp = pcd.find("VIEWPOINT"), vpe = pcd.find('\n', vp) + 1;
  EXPECT_NO_THROW(checkPcdBytes("# a comment\n\n" + pcd.substr(0, vp) + pcd.substr(vpe), "x.pcd"));
}

// PCL 1.13 reads header lines past DATA until a line that is not one (found
// by the fuzzer: a second FIELDS/COUNT after DATA made it read a 56-byte
// point from 16-byte data, a heap overflow in fromPCLPointCloud2).
TEST(PcdCheck, DataThatReadsAsMoreHeaderIsRefused) {
  const std::string pcd = smallPcd("binary");
  const std::size_t b = bodyStart(pcd);
  EXPECT_HAS(errorOf(pcd.substr(0, b) + "\n# x\nCOUNT 11 1 1 1 1 1\n" + pcd.substr(b)),
             "x.pcd: line 14, after the DATA line, starts with 'COUNT': PCL would read it as more header");
  EXPECT_HAS(errorOf(pcd.substr(0, b) + "DATA ascii\n" + pcd.substr(b)), "starts with 'DATA'");
  // PCL trims \f \v (boost::trim) before it looks for '#': "\f# x" is a comment to it
  EXPECT_HAS(errorOf(pcd.substr(0, b) + "\f# x\nCOUNT 2 1 1 1\n" + pcd.substr(b)),
             "x.pcd: line 13, after the DATA line, starts with 'COUNT'");
  // a whitespace-only line ends PCL's header: before DATA it is an error
  const std::size_t w = pcd.find("WIDTH");
  EXPECT_HAS(errorOf(pcd.substr(0, w) + " \t\n" + pcd.substr(w)), "header line 7 is blank but not empty");
}

TEST(PcdCheck, LoadFrameNeedsFloatXyz) {
  TempDir d("pcd");
  test::writeText(d / "x.pcd", setHeader(smallPcd("binary"), "TYPE", "F F U U"));
  try {
    loadFrame(d / "x.pcd");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_HAS(std::string(e.what()), "field 'z' is TYPE U SIZE 4 COUNT 1 (semloc reads x y z as TYPE F SIZE 4 COUNT 1)");
  }
}

// ---- the real frames: unchanged, in every encoding; and what the check costs
TEST(PcdCheck, RealKinectFramesLoadUnchangedAndTheCheckIsCheap) {
  for (const auto& p : test::kinectFrames()) {
    const PcdInfo h = checkPcd(p);
    EXPECT_EQ(h.points, 640u * 480u) << p;
    const FrameCloud f = loadFrame(p);
    EXPECT_EQ(f.cloud->width, 640u);
    EXPECT_EQ(f.cloud->height, 480u);
    EXPECT_TRUE(f.has_color);
    pcl::PointCloud<PointT> direct;
    ASSERT_EQ(pcl::io::loadPCDFile(p, direct), 0);
    ASSERT_EQ(direct.size(), f.cloud->size());
    for (std::size_t i = 0; i < direct.size(); i += 997) {
      const auto &a = direct[i], &b = (*f.cloud)[i];
      EXPECT_TRUE((std::isnan(a.x) && std::isnan(b.x)) || (a.x == b.x && a.y == b.y && a.z == b.z)) << p << " " << i;
      EXPECT_EQ(a.rgba, b.rgba);
    }
  }
  // one 640x480 frame in each encoding: time checkPcd alone and loadFrame (which includes it)
  TempDir d("pcd");
  const FrameCloud f = loadFrame(test::kinectDir() + "/office1.pcd");
  pcl::PCDWriter wr;
  wr.writeASCII(d / "a.pcd", *f.cloud);
  wr.writeBinary(d / "b.pcd", *f.cloud);
  wr.writeBinaryCompressed(d / "c.pcd", *f.cloud);
  for (const char* name : {"a.pcd", "b.pcd", "c.pcd"}) {
    using clock = std::chrono::steady_clock;
    const std::string p = d / name;
    double check = 1e9, load = 1e9;
    for (int r = 0; r < 3; ++r) {
      auto t0 = clock::now();
      checkPcd(p);
      auto t1 = clock::now();
      const FrameCloud g = loadFrame(p);
      auto t2 = clock::now();
      check = std::min(check, std::chrono::duration<double, std::milli>(t1 - t0).count());
      load = std::min(load, std::chrono::duration<double, std::milli>(t2 - t1).count());
      EXPECT_EQ(g.cloud->size(), 640u * 480u);
    }
    std::cout << "640x480 " << checkPcd(p).data << ": checkPcd " << check << " ms, loadFrame " << load
              << " ms (including the check)" << std::endl;
    EXPECT_LT(check, load);
  }
}
