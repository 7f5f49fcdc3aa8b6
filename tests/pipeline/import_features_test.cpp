// import-features, the real executable: a feature matrix made "elsewhere"
// (here: the toy histograms) imported from CSV, .npy and HDF5 for a train and
// a test sequence, then train (svm), classify, smooth, score and validate on
// it unchanged; the svm's predictions cross-checked against libsvm's own
// command-line tools (svm-train -t 4 on the precomputed chi-square kernel,
// svm-predict); and the stage's error paths (exit 1, the file named, no
// output left behind).
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>

#include "semloc/h5io.hpp"
#include "semloc/hash.hpp"
#include "semloc/kernels.hpp"
#include "semloc/model.hpp"
#include "semloc/schema.hpp"
#include "test_support.hpp"
#include "toy_histograms.hpp"

using namespace semloc::test;

namespace {

constexpr int kClasses = 3;
const char* kCodes[] = {"CR", "HA", "PO"};

std::string id(const std::string& seq, std::size_t i) {
  char b[32];
  std::snprintf(b, sizeof b, "%s-%03zu", seq.c_str(), i);
  return b;
}

/// A manifest whose sequences hold the toys' frames (clouds are never read).
void writeManifest(const TempDir& d, const Toy& train, const Toy& test) {
  std::string s = R"({"classes":[{"code":"CR"},{"code":"HA"},{"code":"PO"}],"sequences":{)";
  for (auto [name, t] : {std::pair<std::string, const Toy*>{"train", &train}, {"test", &test}}) {
    s += std::string(name == "train" ? "" : ",") + "\"" + name + "\":[";
    for (std::size_t i = 0; i < t->x.rows; ++i)
      s += std::string(i ? "," : "") + R"({"id":")" + id(name, i) + R"(","cloud":")" + name + "/" +
           std::to_string(i) + R"(.pcd","label":")" + kCodes[t->y[i]] + "\"}";
    s += "]";
  }
  writeText(d / "m.json", s + "}}");
}

std::vector<std::size_t> shuffled(std::size_t n, unsigned seed) {
  std::vector<std::size_t> p(n);
  std::iota(p.begin(), p.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(p.begin(), p.end(), rng);
  return p;
}

std::string npyFortranF8(const semloc::Matrix& x, const std::vector<std::size_t>& order) {
  std::string h = "{'descr': '<f8', 'fortran_order': True, 'shape': (" + std::to_string(order.size()) + ", " +
                  std::to_string(x.cols) + "), }";
  while ((10 + h.size() + 1) % 64) h += ' ';
  h += '\n';
  std::string out = std::string("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(h.size() & 0xff);
  out += static_cast<char>(h.size() >> 8);
  out += h;
  for (std::size_t c = 0; c < x.cols; ++c)
    for (auto r : order) {
      const double v = x.row(r)[c];
      out.append(reinterpret_cast<const char*>(&v), 8);
    }
  return out;
}

void expectFailsNaming(const std::string& cmd, const std::string& file, const std::string& out,
                       const std::string& what) {
  auto r = run(cmd);
  EXPECT_EQ(r.exit_code, 1) << cmd << "\n" << r.output;
  EXPECT_NE(r.output.find("import-features: error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(file), std::string::npos) << "error must name " << file << ":\n" << r.output;
  EXPECT_NE(r.output.find(what), std::string::npos) << "error must say " << what << ":\n" << r.output;
  EXPECT_FALSE(fs::exists(out)) << out << " left behind";
  for (const auto& e : fs::directory_iterator(fs::path(out).parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << "temporary " << e.path() << " left behind";
}

/// libsvm's precomputed-kernel format: "label 0:serial 1:K(x, sv_1) ... n:K(x, sv_n)".
void writeKernelFile(const std::string& path, const semloc::Matrix& x, const std::vector<std::int32_t>& y,
                     const semloc::Matrix& train, double gamma) {
  std::ofstream f(path);
  char buf[64];
  for (std::size_t i = 0; i < x.rows; ++i) {
    f << y[i] << " 0:" << (i + 1);
    for (std::size_t j = 0; j < train.rows; ++j) {
      // semloc's chi2 sums in 8 lanes; the kernel written is exactly the one semloc fed libsvm
      const double k = std::exp(-gamma * semloc::chi2Distance(x.row(i), train.row(j), x.cols));
      std::snprintf(buf, sizeof buf, " %zu:%.17g", j + 1, k);
      f << buf;
    }
    f << "\n";
  }
}

}  // namespace

TEST(ImportFeatures, CsvNpyAndHdf5ThroughTrainClassifySmoothScoreMatchLibsvmTools) {
  TempDir d("import");
  const Toy train = toyData(kClasses, 15, 8, 0.8, 11), test = toyData(kClasses, 20, 8, 0.8, 12);
  writeManifest(d, train, test);

  // train: CSV with a header, rows in a shuffled order, values at float32 precision
  {
    std::ostringstream csv;
    csv << "frame";
    for (std::size_t c = 0; c < train.x.cols; ++c) csv << ",f" << c;
    csv << "\r\n";
    csv.precision(9);
    for (auto r : shuffled(train.x.rows, 1)) {
      csv << id("train", r);
      for (std::size_t c = 0; c < train.x.cols; ++c) csv << "," << train.x.row(r)[c];
      csv << "\n";
    }
    writeText(d / "train.csv", csv.str());
  }
  // test: a float64 Fortran-order .npy in a shuffled order with an ids file,
  // and the same as HDF5 with a fixed-length string dataset of ids
  const auto order = shuffled(test.x.rows, 2);
  writeText(d / "test.npy", npyFortranF8(test.x, order));
  std::string ids;
  for (auto r : order) ids += id("test", r) + "\n";
  writeText(d / "test-ids.txt", ids);
  {
    H5::H5File f(d / "test.h5", H5F_ACC_TRUNC);
    const hsize_t dims[2] = {test.x.rows, test.x.cols}, n[1] = {test.x.rows};
    std::vector<float> rows;
    std::string names;
    for (auto r : order) {
      rows.insert(rows.end(), test.x.row(r), test.x.row(r) + test.x.cols);
      std::string s = id("test", r);
      s.resize(16, '\0');
      names += s;
    }
    f.createGroup("net").createDataSet("embedding", H5::PredType::IEEE_F32LE, H5::DataSpace(2, dims))
        .write(rows.data(), H5::PredType::NATIVE_FLOAT);
    H5::StrType t(H5::PredType::C_S1, 16);
    f.createDataSet("frame_ids", t, H5::DataSpace(1, n)).write(names.data(), t);
  }

  const std::string imp = bin("import-features") + " --manifest " + (d / "m.json");
  auto r = run(imp + " --sequence train --matrix " + (d / "train.csv") + " --feature toy --out " + (d / "h-train.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("import-features:   --matrix = " + (d / "train.csv")), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wrote " + (d / "h-train.h5") + ": 45 frames of dimension 8"), std::string::npos)
      << r.output;
  r = run(imp + " --sequence test --matrix " + (d / "test.npy") + " --ids " + (d / "test-ids.txt") +
          " --feature toy --out " + (d / "h-test.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(imp + " --sequence test --matrix " + (d / "test.h5") + " --dataset net/embedding --ids-dataset frame_ids" +
          " --feature toy --out " + (d / "h-test-from-h5.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // the artifacts: manifest order, the values as given, provenance naming the files and their hashes
  const auto htr = semloc::readHistograms(d / "h-train.h5");
  const auto hte = semloc::readHistograms(d / "h-test.h5");
  EXPECT_EQ(htr.encoding, "imported");
  EXPECT_EQ(htr.feature, "toy");
  EXPECT_EQ(htr.detector, "none");
  EXPECT_EQ(htr.prov.stage, "import-features");
  EXPECT_EQ(htr.histograms.data, train.x.data);
  EXPECT_EQ(htr.frames.label, train.y);
  EXPECT_EQ(htr.frames.id[5], id("train", 5));
  EXPECT_EQ(htr.descriptors, std::vector<std::uint64_t>(45, 1));
  EXPECT_EQ(hte.histograms.data, test.x.data);
  EXPECT_EQ(semloc::readHistograms(d / "h-test-from-h5.h5").histograms.data, test.x.data);
  EXPECT_EQ(htr.prov.params["format"], "csv");
  EXPECT_EQ(htr.prov.params["sequence"], "train");
  EXPECT_EQ(hte.prov.params["ids"], "ids file");
  ASSERT_EQ(hte.prov.inputs.size(), 3u) << hte.prov.inputs.dump();
  EXPECT_EQ(hte.prov.inputs[0]["path"], d / "m.json");
  EXPECT_EQ(hte.prov.inputs[1]["path"], d / "test.npy");
  EXPECT_EQ(hte.prov.inputs[1]["xxh3_64"], semloc::hashFile(d / "test.npy"));
  EXPECT_EQ(hte.prov.inputs[2]["path"], d / "test-ids.txt");
  EXPECT_EQ(hte.prov.inputs[2]["xxh3_64"], semloc::hashFile(d / "test-ids.txt"));
  EXPECT_EQ(htr.prov.inputs[1]["xxh3_64"], semloc::hashFile(d / "train.csv"));

  // the stages after it, unchanged: C and gamma_scale fixed (no CV grid)
  r = run(bin("train") + " --histograms " + (d / "h-train.h5") +
          " --classifier svm --param cv_folds=0 --param C=10 --param gamma_scale=1 --seed 1 --out " + (d / "model.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("classify") + " --model " + (d / "model.h5") + " --histograms " + (d / "h-test.h5") + " --out " +
          (d / "pred.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("classify") + " --model " + (d / "model.h5") + " --histograms " + (d / "h-test-from-h5.h5") +
          " --out " + (d / "pred-h5.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("smooth") + " --predictions " + (d / "pred.h5") + " --model " + (d / "model.h5") +
          " --method hmm --out " + (d / "smoothed.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* p : {"pred.h5", "smoothed.h5"}) {
    r = run(bin("score") + " --predictions " + (d / p) + " --out-dir " + (d / (std::string("report-") + p)));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("accuracy"), std::string::npos) << r.output;
  }
  r = run(bin("validate") + " --histograms " + (d / "h-train.h5") + " --classifier knn --folds 3 --out " +
          (d / "val.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // a test matrix under another feature name is another feature
  r = run(imp + " --sequence test --matrix " + (d / "test.npy") + " --ids " + (d / "test-ids.txt") + " --out " +
          (d / "h-test-other.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(bin("classify") + " --model " + (d / "model.h5") + " --histograms " + (d / "h-test-other.h5") + " --out " +
          (d / "pred-other.h5"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("histograms are imported/imported/none but the model was trained on imported/toy/none"),
            std::string::npos)
      << r.output;

  const auto pred = semloc::readPredictions(d / "pred.h5");
  EXPECT_EQ(semloc::readPredictions(d / "pred-h5.h5").predictions.label, pred.predictions.label);
  const auto model = semloc::readModel(d / "model.h5");
  const double C = model.info.fit_info.at("C").get<double>(), gamma = model.info.fit_info.at("gamma").get<double>();
  EXPECT_EQ(C, 10.0);
  // gamma = gamma_scale / mean chi2 over training pairs i < j (chi2 = sum (x-y)^2/(x+y), 0/0 = 0), recomputed
  double sum = 0;
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < htr.histograms.rows; ++i)
    for (std::size_t j = i + 1; j < htr.histograms.rows; ++j, ++pairs) {
      double c2 = 0;
      for (std::size_t k = 0; k < htr.histograms.cols; ++k) {
        const double x = htr.histograms.row(i)[k], y = htr.histograms.row(j)[k];
        if (x + y > 0) c2 += (x - y) * (x - y) / (x + y);
      }
      EXPECT_NEAR(c2, semloc::chi2Distance(htr.histograms.row(i), htr.histograms.row(j), htr.histograms.cols),
                  1e-12 * std::max(1.0, c2));
      sum += c2;
    }
  EXPECT_NEAR(gamma, 1.0 / (sum / static_cast<double>(pairs)), 1e-12 * gamma);

  // libsvm's own tools on the same kernel: svm-train -s 0 -t 4 -c C -e 0.001, svm-predict
  if (run("command -v svm-train && command -v svm-predict").exit_code != 0)
    GTEST_SKIP() << "svm-train/svm-predict not installed (Debian libsvm-tools): no cross-check";
  writeKernelFile(d / "train.k", htr.histograms, htr.frames.label, htr.histograms, gamma);
  writeKernelFile(d / "test.k", hte.histograms, hte.frames.label, htr.histograms, gamma);
  char c_text[64];
  std::snprintf(c_text, sizeof c_text, "%.17g", C);
  r = run("svm-train -q -s 0 -t 4 -c " + std::string(c_text) + " -e 0.001 -m 100 -h 1 " + (d / "train.k") + " " +
          (d / "libsvm.model"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run("svm-predict " + (d / "test.k") + " " + (d / "libsvm.model") + " " + (d / "libsvm.out"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::istringstream out(readText(d / "libsvm.out"));
  std::vector<int> theirs;
  for (double v; out >> v;) theirs.push_back(static_cast<int>(v));
  ASSERT_EQ(theirs.size(), pred.predictions.label.size());
  std::size_t same = 0, correct = 0;
  for (std::size_t i = 0; i < theirs.size(); ++i) {
    same += theirs[i] == pred.predictions.label[i];
    correct += pred.predictions.label[i] == hte.frames.label[i];
    EXPECT_EQ(theirs[i], pred.predictions.label[i]) << "frame " << hte.frames.id[i];
  }
  // the same support vectors too
  const std::string lm = readText(d / "libsvm.model");
  const auto at = lm.find("total_sv ");
  ASSERT_NE(at, std::string::npos) << lm.substr(0, 400);
  EXPECT_EQ(std::stoi(lm.substr(at + 9)), model.info.fit_info.at("n_sv").get<int>());
  std::cout << "libsvm cross-check: " << same << "/" << theirs.size() << " predictions identical (semloc accuracy "
            << correct << "/" << theirs.size() << ", " << model.info.fit_info.at("n_sv").get<int>()
            << " support vectors, C = " << C << ", gamma = " << gamma << ")" << std::endl;
  EXPECT_GT(correct, theirs.size() / 2) << "a task the svm can learn";
  EXPECT_LT(correct, theirs.size()) << "and not trivially: some errors make the comparison meaningful";
}

TEST(ImportFeatures, ErrorsNameTheFileAndLeaveNoOutput) {
  TempDir d("import-errors");
  const Toy train = toyData(kClasses, 2, 4, 0.5, 3), test = toyData(kClasses, 1, 4, 0.5, 4);
  writeManifest(d, train, test);  // train: 6 frames
  const std::string imp = bin("import-features") + " --manifest " + (d / "m.json") + " --sequence train";
  const std::string out = d / "h.h5";
  std::string good;
  for (std::size_t i = 0; i < 6; ++i) good += id("train", i) + ",0.1,0.2,0.3,0.4\n";
  writeText(d / "bad-line.csv", good + "train-009,0.1,0.2,zz,0.4\n");
  expectFailsNaming(imp + " --matrix " + (d / "bad-line.csv") + " --out " + out, d / "bad-line.csv", out,
                    "line 7, field 4: 'zz' is not a number");
  writeText(d / "nan.csv", good.substr(0, good.size() - 4) + "nan\n");
  expectFailsNaming(imp + " --matrix " + (d / "nan.csv") + " --out " + out, d / "nan.csv", out,
                    "line 6, field 5: value 'nan' is not finite");
  writeText(d / "dup.csv", good + id("train", 2) + ",1,1,1,1\n" + "elsewhere,1,1,1,1\n");
  expectFailsNaming(imp + " --matrix " + (d / "dup.csv") + " --out " + out, d / "dup.csv", out,
                    "1 duplicate id(s): 'train-002' (line 3 and line 7); 1 unknown id(s), not frames of it: "
                    "'elsewhere' (line 8)");
  writeText(d / "short.csv", good.substr(0, good.find('\n') + 1));
  expectFailsNaming(imp + " --matrix " + (d / "short.csv") + " --out " + out, d / "short.csv", out,
                    "frame ids do not match sequence 'train' of " + (d / "m.json") +
                        ": 5 missing frame(s) with no row: 'train-001'");
  // .npy without ids: manifest order, so the row count must match
  std::string h = "{'descr': '<f4', 'fortran_order': False, 'shape': (5, 2), }";
  writeText(d / "five.npy", std::string("\x93NUMPY\x01\x00", 8) + static_cast<char>(h.size()) + '\0' + h +
                                std::string(40, '\0'));
  expectFailsNaming(imp + " --matrix " + (d / "five.npy") + " --out " + out, d / "five.npy", out,
                    "5 rows, but sequence 'train' of " + (d / "m.json") + " has 6 frames");
  writeText(d / "ids.txt", "a\nb\n");
  expectFailsNaming(imp + " --matrix " + (d / "five.npy") + " --ids " + (d / "ids.txt") + " --out " + out,
                    d / "ids.txt", out, "2 frame ids, but the matrix " + (d / "five.npy") + " has 5 rows");
  writeText(d / "x.npy", std::string("\x93NUMPY\x01\x00", 8) + "garbage");
  expectFailsNaming(imp + " --matrix " + (d / "x.npy") + " --out " + out, d / "x.npy", out, ".npy header");
  writeText(d / "m.txt", "1 2 3\n");
  expectFailsNaming(imp + " --matrix " + (d / "m.txt") + " --out " + out, d / "m.txt", out,
                    "unknown matrix format '.txt'");
  expectFailsNaming(imp + " --matrix " + (d / "none.csv") + " --out " + out, d / "none.csv", out,
                    "no such matrix file");
  expectFailsNaming(imp + " --matrix " + (d / "bad-line.csv") + " --dataset x --out " + out, d / "bad-line.csv", out,
                    "--dataset names a dataset of an HDF5 matrix");
  expectFailsNaming(imp + " --matrix " + (d / "bad-line.csv") + " --ids " + (d / "ids.txt") + " --out " + out,
                    d / "bad-line.csv", out, "a CSV's first column holds the frame ids");
  writeText(d / "m.h5", "");
  expectFailsNaming(imp + " --matrix " + (d / "m.h5") + " --out " + out, d / "m.h5", out, "--dataset is required");
  writeText(d / "good.csv", good);
  expectFailsNaming(bin("import-features") + " --manifest " + (d / "m.json") + " --sequence nope --matrix " +
                        (d / "good.csv") + " --out " + out,
                    d / "m.json", out, "no sequence 'nope'");
  // and the good one works, with a note on negative values
  writeText(d / "neg.csv", good.substr(0, good.size() - 4) + "-0.4\n");
  auto r = run(imp + " --matrix " + (d / "neg.csv") + " --out " + out);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("note: 1 negative values"), std::string::npos) << r.output;
  r = run(bin("import-features") + " --manifest " + (d / "m.json") + " --matrix x.csv --out " + out);
  EXPECT_EQ(r.exit_code, 2) << "a missing required option is a usage error:\n" << r.output;
}
