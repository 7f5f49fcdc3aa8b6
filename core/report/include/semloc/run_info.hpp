#pragma once
// RunInfo: the run record of one pipeline run, the object that
// pipelines/stages.mk passes to `score --run-info` and that score stores as
// "run" in report.json; grid-report reads it back to place the run in the grid.
//
//   {"detector": "harris3d", "feature": "shot", "k": 50, "encoding": "vlad",
//    "pyramid": "spm", "classifier": "svm", "smooth": "hmm", "train": "train",
//    "test": "test"}
//
// detector ("none" for a global descriptor), feature (a fusion is a '+' list,
// "pfhrgb+shotcolor"), k (the dictionary size, an integer >= 0; 0 for a global
// descriptor) and classifier are required: they are the run's cell. encoding
// (absent: "bow", the paper's hard Bag of Words; "global" for a global
// descriptor's run) and pyramid (absent: "none") complete the cell of the
// runs that have them. smooth (absent: no smoothing, "none"), train and test
// (the sequences) are optional: a record without them is written back without
// them, so toJson(fromJson(j)) == j for every record fromJson accepts. Any
// other key is refused.
//
// A new dimension of the grid is one member below plus its line in fields():
// reading, validation and writing go through that table.
#include <optional>
#include <string>
#include <tuple>

#include "semloc/params.hpp"

namespace semloc {

struct RunInfo {
  std::string detector;
  std::string feature;
  long long k = 0;
  std::optional<std::string> encoding;
  std::optional<std::string> pyramid;
  std::string classifier;
  std::optional<std::string> smooth;
  std::optional<std::string> train;
  std::optional<std::string> test;

  /// The JSON object (keys in nlohmann's order, as score has always written
  /// them); optional fields only when set.
  Json toJson() const;
  /// Validates `j`: an object, every required key, each value of its
  /// field's type (string; k a non-negative integer), no other key. Errors
  /// are "<where>: ..." and name the key.
  static RunInfo fromJson(const Json& j, const std::string& where);

  /// The smoothing method, "none" when absent or empty.
  std::string smoothing() const { return smooth && !smooth->empty() ? *smooth : "none"; }
  /// The encoding of the histograms, "bow" when absent or empty (reports
  /// written before the key existed are the paper's hard BoW).
  std::string encodingName() const { return encoding && !encoding->empty() ? *encoding : "bow"; }
  /// The spatial pyramid, "none" when absent or empty.
  std::string pyramidName() const { return pyramid && !pyramid->empty() ? *pyramid : "none"; }

  /// One entry per field: its JSON key and its member. A plain member is
  /// required, a std::optional one may be absent.
  template <class T>
  struct Field {
    const char* key;
    T RunInfo::*member;
  };
  static auto fields();

  bool operator==(const RunInfo&) const = default;
};

inline auto RunInfo::fields() {
  return std::tuple{
      Field<std::string>{"detector", &RunInfo::detector},
      Field<std::string>{"feature", &RunInfo::feature},
      Field<long long>{"k", &RunInfo::k},
      Field<std::optional<std::string>>{"encoding", &RunInfo::encoding},
      Field<std::optional<std::string>>{"pyramid", &RunInfo::pyramid},
      Field<std::string>{"classifier", &RunInfo::classifier},
      Field<std::optional<std::string>>{"smooth", &RunInfo::smooth},
      Field<std::optional<std::string>>{"train", &RunInfo::train},
      Field<std::optional<std::string>>{"test", &RunInfo::test},
  };
}

}  // namespace semloc
