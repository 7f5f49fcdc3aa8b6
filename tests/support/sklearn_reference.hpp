#pragma once
// The classifier cross-checks' independent side: scikit-learn, run by
// tests/core/plugins/sklearn_reference.py on rows written as text (every float
// exactly: %.9g). Needs /usr/bin/python3 with numpy and scikit-learn
// (tools/install-deps --with-bench); haveSklearn() says whether they are there.
#include <cstdio>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "semloc/matrix.hpp"
#include "semloc/params.hpp"
#include "test_support.hpp"

namespace semloc::test {

inline bool haveSklearn() {
  return run("/usr/bin/python3 -c 'import numpy, sklearn' 2>&1").exit_code == 0;
}

inline void writeMatrixText(const std::string& path, const Matrix& m) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  for (std::size_t r = 0; r < m.rows; ++r) {
    for (std::size_t c = 0; c < m.cols; ++c) std::fprintf(f, c ? " %.9g" : "%.9g", static_cast<double>(m.row(r)[c]));
    std::fprintf(f, "\n");
  }
  std::fclose(f);
}

/// reference.json of `sklearn_reference.py mode` on (train, y), test and params.
inline Json sklearnReference(const std::string& mode, const Matrix& train, const std::vector<std::int32_t>& y,
                             const Matrix& test, const Json& params) {
  TempDir dir("sklearn-ref");
  writeMatrixText(dir / "train_x.txt", train);
  writeMatrixText(dir / "test_x.txt", test);
  std::string labels;
  for (auto v : y) labels += std::to_string(v) + "\n";
  writeText(dir / "train_y.txt", labels);
  writeText(dir / "params.json", params.dump());
  const auto r = run("/usr/bin/python3 " + sourceDir() + "/tests/core/plugins/sklearn_reference.py " + mode + " " +
                     dir.path().string());
  if (r.exit_code != 0) throw std::runtime_error("sklearn_reference.py " + mode + " failed:\n" + r.output);
  return Json::parse(readText(dir / "reference.json"));
}

}  // namespace semloc::test
