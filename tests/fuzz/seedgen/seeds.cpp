// Seeds of the fuzz targets image (JPEG, via stb_image_write) and mat
// (.mat v5 and v7.3 files in the ImageCLEF 2014 and NYU Depth v2 layouts, via
// libmatio, as importers_test.cpp writes them), into tests/fuzz/corpus/:
//
//   g++ -std=c++20 -O1 -Icore/io/include tests/fuzz/seedgen/seeds.cpp -o /tmp/seeds $(pkg-config --cflags --libs stb matio)
//   /tmp/seeds tests/fuzz/corpus
//
// The frame names the ImageCLEF seeds give are files that fuzz_mat.cpp puts
// under its scratch root (d1.pcd, v1.png, trainingDepth/d3.pcd, ...).
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <matio.h>
#include <stb_image_write.h>

#include "semloc/matwrite.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

std::string dir;

void check(bool ok, const std::string& what) {
  if (!ok) {
    std::fprintf(stderr, "seeds: %s failed\n", what.c_str());
    std::exit(1);
  }
}

void jpeg(const std::string& name, int w, int h, int ch, int quality) {
  std::vector<unsigned char> px(static_cast<std::size_t>(w) * h * ch);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<unsigned char>((i * 37 + i / 5 * 11) % 256);
  check(stbi_write_jpg((dir + "/image/" + name).c_str(), w, h, ch, px.data(), quality) != 0, name);
}

using semloc::mat::cellOfStrings;
matvar_t* cell(const char* name, const std::vector<std::string>& v, bool row) { return cellOfStrings(name, v, row); }

/// ImageCLEF 2014's Configuration: a training part of 3 frames and a
/// validation part of 2, 10 classes (or the first 3: a v7.3 file of 10 is
/// 24 KB), 3 objects (the real one has 8).
void clef(const std::string& name, mat_ft version, matio_compression z, std::size_t classes = 10) {
  const std::string file = dir + "/mat/" + name;
  mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, version);
  check(mat != nullptr, file);
  const char* top[] = {"trainingInfo", "testInfo", "labelClasses", "labelObjects"};
  std::size_t one[2] = {1, 1};
  matvar_t* conf = Mat_VarCreateStruct("Configuration", 2, one, top, 4);
  const std::vector<std::vector<std::string>> depth = {{"d1.pcd", "trainingDepth/d3.pcd", "d2.pcd"},
                                                       {"validationDepth/d4.pcd", "d5.pcd"}};
  const std::vector<std::vector<std::string>> visual = {{"v1.png", "v3.png", "trainingVisual/v2.png"},
                                                        {"v4.png", "testVisual/v5.png"}};
  const std::vector<std::vector<std::uint8_t>> cls = {{1, static_cast<std::uint8_t>(classes), 2}, {3, 3}};
  for (int part = 0; part < 2; ++part) {
    const std::size_t n = cls[part].size(), objs = 3;
    std::vector<std::uint8_t> obj(objs * n, 0), c = cls[part];
    for (std::size_t i = 0; i < n; ++i) obj[i % objs + objs * i] = 1;
    const char* f[] = {"visualPath", "depthPath", "class", "objectAppearance"};
    matvar_t* info = Mat_VarCreateStruct(nullptr, 2, one, f, 4);
    Mat_VarSetStructFieldByName(info, "visualPath", 0, cell(nullptr, visual[part], false));
    Mat_VarSetStructFieldByName(info, "depthPath", 0, cell(nullptr, depth[part], false));
    std::size_t cd[2] = {1, n}, od[2] = {objs, n};
    Mat_VarSetStructFieldByName(info, "class", 0, Mat_VarCreate(nullptr, MAT_C_UINT8, MAT_T_UINT8, 2, cd, c.data(), 0));
    Mat_VarSetStructFieldByName(info, "objectAppearance", 0,
                                Mat_VarCreate(nullptr, MAT_C_UINT8, MAT_T_UINT8, 2, od, obj.data(), 0));
    Mat_VarSetStructFieldByName(conf, part ? "testInfo" : "trainingInfo", 0, info);
  }
  std::vector<std::string> names = {"Corridor", "HallEntrance", "ProfessorRoom", "StudentsRoom", "TechnicalRoom",
                                    "Toilet", "Secretary", "Videoconference", "Warehouse", "ElevatorArea"};
  names.resize(classes);
  Mat_VarSetStructFieldByName(conf, "labelClasses", 0, cell(nullptr, names, true));
  Mat_VarSetStructFieldByName(conf, "labelObjects", 0, cell(nullptr, {"Extinguisher", "Chair", "Fridge"}, true));
  check(Mat_VarWrite(mat, conf, z) == 0, file);
  Mat_VarFree(conf);
  Mat_Close(mat);
}

/// NYU Depth v2's labelled layout: depths H x W x N (single, metres), images
/// H x W x 3 x N (uint8), sceneTypes and scenes (N x 1 cells); 3 x 2 x 4.
void nyu(const std::string& name, mat_ft version) {
  const std::string file = dir + "/mat/" + name;
  mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, version);
  check(mat != nullptr, file);
  const std::size_t H = 3, W = 2, N = 4;
  std::vector<float> depths(H * W * N);
  for (std::size_t i = 0; i < depths.size(); ++i) depths[i] = i % 5 == 0 ? 0.0f : 0.5f + 0.25f * static_cast<float>(i);
  std::vector<std::uint8_t> images(H * W * 3 * N);
  for (std::size_t i = 0; i < images.size(); ++i) images[i] = static_cast<std::uint8_t>(i * 9);
  std::size_t dd[3] = {H, W, N}, id[4] = {H, W, 3, N};
  for (matvar_t* v : {Mat_VarCreate("images", MAT_C_UINT8, MAT_T_UINT8, 4, id, images.data(), 0),
                      Mat_VarCreate("depths", MAT_C_SINGLE, MAT_T_SINGLE, 3, dd, depths.data(), 0),
                      cell("sceneTypes", {"kitchen", "office", "kitchen", "bedroom"}, false),
                      cell("scenes", {"kitchen_0001", "office_0003", "kitchen_0002", "bedroom_0001"}, false)}) {
    check(Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE) == 0, file);
    Mat_VarFree(v);
  }
  Mat_Close(mat);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: seeds CORPUS_DIR\n");
    return 2;
  }
  dir = argv[1];
  jpeg("seed-rgb.jpg", 8, 6, 3, 75);
  jpeg("seed-grey.jpg", 8, 8, 1, 90);
  clef("seed-clef-v5.mat", MAT_FT_MAT5, MAT_COMPRESSION_NONE);
  clef("seed-clef-v5-zlib.mat", MAT_FT_MAT5, MAT_COMPRESSION_ZLIB);
  clef("seed-clef-v73.mat", MAT_FT_MAT73, MAT_COMPRESSION_NONE, 3);
  nyu("seed-nyu-v5.mat", MAT_FT_MAT5);
  nyu("seed-nyu-v73.mat", MAT_FT_MAT73);
  return 0;
}
