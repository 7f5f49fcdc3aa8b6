// Fuzz target "h5": any bytes as an HDF5 artifact, opened with every reader
// of the schema (keypoints, descriptors, dictionary, histograms, predictions,
// and the model of semloc/model.hpp, which makes the classifier plug-in and
// loads it). Each must accept or throw semloc::Error naming the file.
#include <H5Cpp.h>

#include "fuzz_common.hpp"
#include "semloc/error.hpp"
#include "semloc/h5io.hpp"
#include "semloc/model.hpp"
#include "semloc/schema.hpp"

namespace semloc::fuzz_h5 {
template <class F>
void expectOnlySemlocErrors(F&& f) {
  try {
    f();
  } catch (const semloc::Error&) {
  }
}
}  // namespace semloc::fuzz_h5

extern "C" int SEMLOC_FUZZ_ENTRY(const std::uint8_t* data, std::size_t size) {
  static const std::string file = [] {
    H5::Exception::dontPrint();
    return semloc::fuzz::scratchFile("artifact.h5");
  }();
  using semloc::fuzz_h5::expectOnlySemlocErrors;
  semloc::fuzz::writeFile(file, data, size);
  // The reader of the file's own kind goes deepest; the others stop at the
  // kind check. Opening HDF5 under ASan is slow: when the kind can be read,
  // run its reader only (and every reader when it cannot).
  namespace s = semloc::schema;
  std::string kind;
  try {
    kind = semloc::H5Reader(file).root().attrString(s::kArtifact);
  } catch (...) {
  }
  auto want = [&](const char* k) { return kind.empty() || kind == k; };
  if (want(s::kKeypoints)) expectOnlySemlocErrors([&] { (void)semloc::readKeypoints(file); });
  if (want(s::kDescriptors)) expectOnlySemlocErrors([&] { (void)semloc::readDescriptors(file); });
  if (want(s::kDictionary)) expectOnlySemlocErrors([&] { (void)semloc::readDictionary(file); });
  if (want(s::kHistograms)) expectOnlySemlocErrors([&] { (void)semloc::readHistograms(file); });
  if (want(s::kPredictions)) expectOnlySemlocErrors([&] { (void)semloc::readPredictions(file); });
  if (want(s::kModel)) expectOnlySemlocErrors([&] { (void)semloc::readModel(file); });
  return 0;
}
