#pragma once
// Classification metrics from truth and predicted class indices.
//
// With C classes, N frames, truth t_i and prediction p_i in [0, C):
//   confusion[r][c]   = #{i : t_i = r, p_i = c}      (rows = truth, cols = predicted)
//   support_c         = row sum r = c                (frames whose truth is c)
//   predicted_c       = column sum c                 (frames predicted as c)
//   tp_c              = confusion[c][c]
//   accuracy          = sum_c tp_c / N
//   recall_c          = tp_c / support_c             undefined when support_c = 0
//   precision_c       = tp_c / predicted_c           undefined when predicted_c = 0
//   f1_c              = 2 tp_c / (support_c + predicted_c)
//                       (= 2PR/(P+R), and 0 when tp_c = 0), undefined only when
//                       the class is neither in the truth nor ever predicted
//   balanced_accuracy = mean of recall_c over classes with support_c > 0
//   macro_precision   = mean of precision_c over classes where it is defined
//   macro_f1          = mean of f1_c over classes where it is defined
//                       (classes in the truth or the predictions; as scikit-learn)
//   confusion_normalized[r][c] = confusion[r][c] / support_r, undefined rows when support_r = 0
// Undefined values are std::nullopt: JSON null, "–" in Markdown, left out of
// every macro average.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace semloc {

struct ClassMetrics {
  std::int64_t support = 0;        // truth count
  std::int64_t predicted = 0;      // prediction count
  std::int64_t true_positive = 0;
  std::optional<double> precision, recall, f1;
};

struct Metrics {
  std::size_t n_classes = 0;
  std::size_t n_frames = 0;
  std::int64_t correct = 0;
  double accuracy = 0.0;
  std::optional<double> balanced_accuracy;  // defined whenever n_frames > 0
  std::optional<double> macro_precision;    // undefined only if nothing was predicted (never, n_frames > 0)
  std::optional<double> macro_f1;
  std::vector<ClassMetrics> per_class;                   // C
  std::vector<std::int64_t> confusion;                   // C*C, row-major, rows = truth
  std::vector<std::optional<double>> confusion_normalized; // C*C, row-normalized

  std::int64_t count(std::size_t truth, std::size_t predicted) const {
    return confusion[truth * n_classes + predicted];
  }
  std::optional<double> normalized(std::size_t truth, std::size_t predicted) const {
    return confusion_normalized[truth * n_classes + predicted];
  }
};

/// Throws semloc::Error when the sizes differ, there are no frames, n_classes
/// is 0, or a label is outside [0, n_classes) (the message gives the frame
/// index; callers add the file name).
Metrics computeMetrics(const std::vector<std::int32_t>& truth,
                       const std::vector<std::int32_t>& predicted, std::size_t n_classes);

/// computeMetrics over the frames whose truth is a class (truth >= 0; -1 is
/// unlabelled), as classify and smooth report accuracy on a test sequence that
/// may be partly unlabelled; std::nullopt when no frame is labelled. Throws
/// as computeMetrics when the sizes differ or a label is outside [0,
/// n_classes) (a frame index in the message counts labelled frames only).
std::optional<Metrics> labelledMetrics(const std::vector<std::int32_t>& truth,
                                       const std::vector<std::int32_t>& predicted, std::size_t n_classes);

}  // namespace semloc
