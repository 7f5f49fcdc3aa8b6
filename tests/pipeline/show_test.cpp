// show on a tiny synthetic building: `make show FRAME=<id>` from the run's
// artifacts, checked against them (the cloud's colours, the words encode's bow
// counted, the predictions' scores as bars), the same bytes at any thread
// count, the PLY read back (PCL; Open3D when installed), the refusals; and the
// live mode on a real Kinect frame, whose answer is localize's.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "png_read.hpp"
#include "semloc/cloud.hpp"
#include "semloc/frame_picture.hpp"
#include "semloc/schema.hpp"
#include "test_support.hpp"

using namespace semloc;
using namespace semloc::test;
using Json = nlohmann::json;

namespace {

const char* kDemo = "--width 96 --height 72 --frames 40 --seed 5";
const std::string kRun = "work/runs/demo/us/fpfh";

Json lastJsonLine(const std::string& out) {
  Json j;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("{\"", 0) == 0) j = Json::parse(line);
  return j;
}

Rgb rgbOf(const std::array<std::uint8_t, 3>& a) { return {a[0], a[1], a[2]}; }

/// The words of a PLY's points (property word).
std::vector<std::int32_t> plyWords(const std::string& path, std::size_t& points) {
  pcl::PCLPointCloud2 c;
  pcl::PLYReader r;
  if (r.read(path, c) != 0) throw std::runtime_error("cannot read " + path);
  points = c.width * c.height;
  const pcl::PCLPointField* w = nullptr;
  for (const auto& f : c.fields)
    if (f.name == "word") w = &f;
  if (!w) throw std::runtime_error(path + " has no word");
  std::vector<std::int32_t> out(points);
  for (std::size_t i = 0; i < points; ++i) std::memcpy(&out[i], c.data.data() + i * c.point_step + w->offset, 4);
  return out;
}

class Show : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("semloc-show");
    const auto r = run(makePipeline(*dir_, kDemo, "DICT=12 THREADS=2"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static TempDir* dir_;
  std::string at(const std::string& rel) const { return *dir_ / rel; }
};
TempDir* Show::dir_ = nullptr;

TEST_F(Show, MakeShowDrawsTheRunsFrameFromItsArtifacts) {
  const auto pred = readPredictions(at(kRun + "/dict-train-k12/svm/predictions-test.h5"));
  const auto desc = readDescriptors(at(kRun + "/descriptors-test.h5"));
  const auto kp = readKeypoints(at("work/runs/demo/us/keypoints-test.h5"));
  const auto hist = readHistograms(at(kRun + "/dict-train-k12/histograms-test.h5"));
  const std::size_t fi = 7;
  const std::string id = pred.frames.id[fi];

  const auto m = run(makePipeline(*dir_, kDemo, "DICT=12 show FRAME=" + id));
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EXPECT_EQ(m.output.find("bin/detect "), std::string::npos) << "show reran a stage:\n" << m.output;
  const std::string png = at(kRun + "/dict-train-k12/svm/show-test/" + id + ".png");
  const std::string ply = at(kRun + "/dict-train-k12/svm/show-test/" + id + ".ply");
  ASSERT_TRUE(fs::exists(png)) << m.output;
  ASSERT_TRUE(fs::exists(ply)) << m.output;
  const Json j = lastJsonLine(m.output);
  ASSERT_FALSE(j.is_null()) << m.output;
  const std::uint64_t nkp = kp.offsets[fi + 1] - kp.offsets[fi];
  EXPECT_EQ(j["keypoints"].get<std::uint64_t>(), nkp);
  EXPECT_EQ(j["descriptors"].get<std::uint64_t>(), desc.offsets[fi + 1] - desc.offsets[fi]);
  EXPECT_EQ(j["dropped"].get<std::uint64_t>(), desc.dropped[fi]);
  EXPECT_EQ(j["label"].get<int>(), pred.predictions.label[fi]);
  EXPECT_EQ(j["true"].get<std::string>(), pred.classes.code[pred.frames.label[fi]]);

  // the PLY: one point per keypoint at its xyz; its words counted are encode's bow histogram of the frame
  std::size_t points = 0;
  const auto words = plyWords(ply, points);
  ASSERT_EQ(points, nkp);
  std::vector<double> count(12, 0.0);
  std::size_t described = 0;
  for (auto w : words)
    if (w >= 0) ++count[static_cast<std::size_t>(w)], ++described;
  ASSERT_EQ(described, desc.offsets[fi + 1] - desc.offsets[fi]);
  for (std::size_t w = 0; w < 12; ++w)
    EXPECT_EQ(static_cast<float>(count[w] / double(described)), hist.histograms.row(fi)[w]) << "word " << w;
  if (run("/usr/bin/python3 -c 'import open3d' 2>&1").exit_code == 0) {
    const auto o3 = run("/usr/bin/python3 -c \"import open3d as o3d, numpy as np; p = o3d.io.read_point_cloud('" +
                        ply + "'); x = np.asarray(p.points); c = np.asarray(p.colors); print(len(x), '%.6f' % x.sum(), '%.6f' % c.sum())\"");
    ASSERT_EQ(o3.exit_code, 0) << o3.output;
    double sx = 0;
    for (std::size_t i = 0; i < 3 * nkp; ++i) sx += kp.xyz[3 * kp.offsets[fi] + i];
    std::istringstream in(o3.output.substr(o3.output.find_last_of('\n', o3.output.size() - 2) + 1));
    std::size_t n = 0;
    double xs = 0, cs = 0;
    in >> n >> xs >> cs;
    EXPECT_EQ(n, nkp) << o3.output;
    EXPECT_NEAR(xs, sx, 1e-3) << o3.output;
    EXPECT_GT(cs, 0.0);
  }

  // the PNG: the cloud's colours away from the keypoints, each isolated keypoint in its word's colour, the bars
  const Png img = readPng(png);
  const FrameCloud frame = loadFrame(at(pred.frames.cloud[fi]));
  const Cloud& c = *frame.cloud;
  FramePicture shape;  // the layout of the picture show drew: the image's size, the classes' bars
  shape.width = static_cast<int>(c.width);
  shape.height = static_cast<int>(c.height);
  shape.scores.assign(pred.classes.size(), 0.5f);
  shape.class_codes = pred.classes.code;
  shape.keypoints.resize(kp.offsets[fi + 1] - kp.offsets[fi]);  // the marks' size follows their density
  const FrameLayout l = frameLayout(shape);
  const int reach = l.marker_radius + 3;  // a mark covers no pixel this far from its centre
  ASSERT_EQ(l.scale, 5);  // 480 / 96
  std::vector<std::pair<int, int>> centres;
  for (std::size_t k = kp.offsets[fi]; k < kp.offsets[fi + 1]; ++k) {
    const auto i = kp.index[k];
    ASSERT_GE(i, 0);
    centres.push_back(l.centre(double(i % c.width), double(i / c.width)));
  }
  std::size_t same = 0;
  for (std::uint32_t v = 0; v < c.height; ++v)
    for (std::uint32_t u = 0; u < c.width; ++u) {
      const int x = l.image_x + int(u) * l.scale + 2, y = l.image_y + int(v) * l.scale + 2;
      bool near = false;
      for (const auto& [cx, cy] : centres) near |= std::abs(cx - x) < reach + 2 && std::abs(cy - y) < reach + 2;
      if (near) continue;
      const PointT& q = c(u, v);
      const bool ok = std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
      ASSERT_EQ(rgbOf(img.at(x, y)), (ok ? Rgb{q.r, q.g, q.b} : kInvalidColour)) << u << "," << v;
      ++same;
    }
  // dense keypoints cover most of a small frame: between their marks, the blocks' far corners show the cloud
  std::size_t corners = 0;
  for (std::uint32_t v = 0; v < c.height; ++v)
    for (std::uint32_t u = 0; u < c.width; ++u) {
      const PointT& q = c(u, v);
      const bool ok = std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
      const int x = l.image_x + int(u) * l.scale + l.scale - 1, y = l.image_y + int(v) * l.scale + l.scale - 1;
      corners += rgbOf(img.at(x, y)) == (ok ? Rgb{q.r, q.g, q.b} : kInvalidColour) ? 1 : 0;
    }
  EXPECT_GT(same + corners, c.width * c.height / 2) << same << " whole blocks, " << corners << " corners";
  std::size_t isolated = 0;
  for (std::size_t a = 0; a < centres.size(); ++a) {
    bool alone = true;
    for (std::size_t b = 0; b < centres.size(); ++b)
      alone &= a == b || std::abs(centres[a].first - centres[b].first) >= reach ||
               std::abs(centres[a].second - centres[b].second) >= reach;
    if (!alone) continue;
    ++isolated;
    const Rgb want = words[a] >= 0 ? wordColour(static_cast<std::uint32_t>(words[a])) : Rgb{255, 255, 255};
    EXPECT_EQ(rgbOf(img.at(centres[a].first, centres[a].second)), want) << "keypoint " << a;
  }
  EXPECT_GT(isolated, centres.size() / 4) << "of " << centres.size();
  const float* scores = pred.predictions.scores.row(fi);
  for (std::size_t k = 0; k < pred.classes.size(); ++k) {
    const Rgb fill = static_cast<int>(k) == pred.predictions.label[fi] ? kPredictedBar : kOtherBar;
    int len = 0;
    while (len < l.bar_len + 5 && rgbOf(img.at(l.bar_x + len, l.bar_y[k] + l.bar_h / 2)) == fill) ++len;
    EXPECT_EQ(len, static_cast<int>(std::lround(l.bar_len * std::fabs(scores[k]) /
                                                 frameLayout([&] {
                                                   FramePicture s = shape;
                                                   s.scores.assign(scores, scores + pred.classes.size());
                                                   return s;
                                                 }()).bar_full)))
        << pred.classes.code[k];
  }

  // the executable itself at 1 and 2 threads: the same bytes as make's
  const std::string args = " --manifest " + at("work/demo/manifest.json") + " --sequence test --frame " + id +
                           " --keypoints " + at("work/runs/demo/us/keypoints-test.h5") + " --descriptors " +
                           at(kRun + "/descriptors-test.h5") + " --dictionary " +
                           at(kRun + "/dict-train-k12/dictionary.h5") + " --predictions " +
                           at(kRun + "/dict-train-k12/svm/predictions-test.h5");
  for (int t : {1, 2}) {
    const auto r = run(bin("show") + " --threads " + std::to_string(t) + args + " --out-dir " + at("t" + std::to_string(t)));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(sameBytes(png, at("t" + std::to_string(t) + "/" + id + ".png"))) << t;
    EXPECT_TRUE(sameBytes(ply, at("t" + std::to_string(t) + "/" + id + ".ply"))) << t;
  }
}

TEST_F(Show, BadInputIsRefusedNamingTheFileWritingNothing) {
  const std::string base = bin("show") + " --manifest " + at("work/demo/manifest.json") + " --out-dir " + at("bad");
  const std::string kt = at("work/runs/demo/us/keypoints-test.h5"), ktr = at("work/runs/demo/us/keypoints-train.h5");
  const std::string dt = at(kRun + "/descriptors-test.h5"), dict = at(kRun + "/dict-train-k12/dictionary.h5");
  const auto id = readKeypoints(kt).frames.id[3];
  struct Bad {
    std::string args, says;
  };
  // another feature's dictionary
  Dictionary other = readDictionary(dict);
  other.feature = "shot";
  writeDictionary(at("shot-dictionary.h5"), other);
  for (const Bad& b : {
           Bad{" --sequence test --frame no-such-frame --keypoints " + kt + " --descriptors " + dt,
               "manifest.json: sequence 'test' has no frame 'no-such-frame'"},
           Bad{" --sequence test --frame " + id + " --keypoints " + ktr + " --descriptors " + dt,
               "keypoints-train.h5: holds the keypoints of sequence 'train', not of 'test'"},
           Bad{" --sequence train --frame " + readKeypoints(ktr).frames.id[0] + " --keypoints " + ktr +
                   " --descriptors " + dt,
               "descriptors-test.h5: holds the descriptors of sequence 'test'"},
           Bad{" --sequence test --frame " + id + " --keypoints " + kt + " --descriptors " + dt + " --dictionary " +
                   at("shot-dictionary.h5"),
               "shot-dictionary.h5: is a dictionary of shot"},
           Bad{" --sequence test --frame " + id + " --keypoints " + kt + " --descriptors " + dt + " --predictions " +
                   at(kRun + "/dict-train-k12/histograms-test.h5"),
               "histograms-test.h5: "},
           Bad{" --sequence test --frame " + id + " --keypoints " + kt, "a run's frame needs --descriptors"},
           Bad{" --sequence test --frame " + id + " --keypoints " + kt + " --descriptors " + dt + " --model m.h5",
               "not both"},
       }) {
    SCOPED_TRACE(b.args);
    const auto r = run(base + b.args);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(b.says), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(at("bad")) && !fs::is_empty(at("bad"))) << r.output;
  }
  // make show without FRAME says what to give
  const auto m = run(makePipeline(*dir_, kDemo, "DICT=12 show"));
  EXPECT_NE(m.exit_code, 0);
  EXPECT_NE(m.output.find("show: give FRAME=<frame id>"), std::string::npos) << m.output;
}

TEST_F(Show, ALiveKinectFrameGetsLocalizesAnswer) {
  const std::string model = at(kRun + "/dict-train-k12/svm/model.h5");
  const std::string frame = kinectDir() + "/office1.pcd";
  const auto loc = run("cd " + dir_->path().string() + " && " + bin("localize") + " --model " + model + " " + frame);
  ASSERT_EQ(loc.exit_code, 0) << loc.output;
  const Json l = lastJsonLine(loc.output);
  const auto s = run("cd " + dir_->path().string() + " && " + bin("show") + " --model " + model + " --cloud " + frame +
                     " --out-dir " + at("live"));
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const Json j = lastJsonLine(s.output);
  EXPECT_EQ(j["class"], l["class"]) << s.output;
  EXPECT_EQ(j["label"], l["label"]);
  EXPECT_EQ(j["scores"], l["scores"]);
  EXPECT_EQ(j["keypoints"], l["keypoints"]);
  EXPECT_EQ(j["descriptors"], l["descriptors"]);
  const Png img = readPng(at("live/office1.png"));
  EXPECT_GT(img.width, 640);
  EXPECT_GE(img.height, 480);
  std::size_t points = 0;
  plyWords(at("live/office1.ply"), points);
  EXPECT_EQ(points, j["keypoints"].get<std::size_t>());
  // the frame's colours where no keypoint's mark covers them (scale 1: the image at 10, 10)
  const FrameCloud f = loadFrame(frame);
  std::size_t same = 0, finite = 0;
  for (std::uint32_t v = 0; v < f.cloud->height; ++v)
    for (std::uint32_t u = 0; u < f.cloud->width; ++u) {
      const PointT& q = (*f.cloud)(u, v);
      if (!std::isfinite(q.z)) continue;
      ++finite;
      same += rgbOf(img.at(10 + int(u), 10 + int(v))) == (Rgb{q.r, q.g, q.b}) ? 1 : 0;
    }
  EXPECT_GT(same, finite / 20) << same << " of " << finite;
}

TEST_F(Show, AnUnorganizedLiveCloudIsProjectedWithTheRecipesCamera) {
  // every third finite point of office1, as an unorganized cloud
  const FrameCloud f = loadFrame(kinectDir() + "/office1.pcd");
  pcl::PointCloud<pcl::PointXYZRGB> u;
  std::size_t finite = 0;
  for (const auto& q : f.cloud->points) {
    if (!std::isfinite(q.z) || finite++ % 3) continue;
    pcl::PointXYZRGB p;
    p.x = q.x, p.y = q.y, p.z = q.z, p.r = q.r, p.g = q.g, p.b = q.b;
    u.push_back(p);
  }
  u.width = static_cast<std::uint32_t>(u.size());
  u.height = 1;
  ASSERT_EQ(pcl::io::savePCDFileBinary(at("unorganized.pcd"), u), 0);
  const std::string model = at(kRun + "/dict-train-k12/svm/model.h5");
  const std::string cd = "cd " + dir_->path().string() + " && ";
  const auto s = run(cd + bin("show") + " --model " + model + " --cloud " + at("unorganized.pcd") + " --out-dir " + at("u"));
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const Json j = lastJsonLine(s.output);
  const auto loc = run(cd + bin("localize") + " --model " + model + " " + at("unorganized.pcd"));
  EXPECT_EQ(j["class"], lastJsonLine(loc.output)["class"]);
  EXPECT_EQ(j["scores"], lastJsonLine(loc.output)["scores"]);
  // the recipe's camera is the demo manifest's: the picture is its width x height, each pixel its nearest point's colour
  const Json cam = Json::parse(readText(at("work/demo/manifest.json")))["camera"];
  FramePicture shape;
  shape.width = cam["width"].get<int>();
  shape.height = cam["height"].get<int>();
  shape.scores.assign(10, 0.5f);
  shape.class_codes.assign(10, "X");
  shape.keypoints.resize(j["keypoints"].get<std::size_t>());
  const FrameLayout l = frameLayout(shape);
  const Png img = readPng(at("u/unorganized.png"));
  ASSERT_GE(img.width, l.image_x + shape.width * l.scale);
  std::vector<float> depth(std::size_t(shape.width) * shape.height, 0.f);
  std::vector<Rgb> colour(depth.size());
  for (const auto& q : u.points) {
    const long x = std::lround(cam["fx"].get<double>() * q.x / q.z + cam["cx"].get<double>());
    const long y = std::lround(cam["fy"].get<double>() * q.y / q.z + cam["cy"].get<double>());
    if (x < 0 || y < 0 || x >= shape.width || y >= shape.height) continue;
    const std::size_t i = std::size_t(y) * shape.width + std::size_t(x);
    if (depth[i] == 0.f || q.z < depth[i]) depth[i] = q.z, colour[i] = Rgb{q.r, q.g, q.b};
  }
  std::size_t filled = 0, same = 0;
  for (int y = 0; y < shape.height; ++y)
    for (int x = 0; x < shape.width; ++x) {
      const std::size_t i = std::size_t(y) * shape.width + std::size_t(x);
      if (depth[i] == 0.f) continue;
      ++filled;
      same += rgbOf(img.at(l.image_x + x * l.scale + l.scale - 1, l.image_y + y * l.scale + l.scale - 1)) == colour[i];
    }
  EXPECT_GT(filled, depth.size() / 2);
  EXPECT_GT(same, filled / 2) << same << " of " << filled;
}

}  // namespace
