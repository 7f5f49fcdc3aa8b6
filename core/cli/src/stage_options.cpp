#include "semloc/stage_options.hpp"

#include "semloc/error.hpp"
#include "semloc/pipeline.hpp"

namespace semloc {

void TrainStageOptions::check() const {
  if (calibration_folds == 1) throw Error("--calibration-folds must be 0 (none) or at least 2, got 1");
}

void EncodeStageOptions::check() const {
  (void)EncodingSpec::make(encoder, params, pyramid);
  const bool none = Pyramid::parse(pyramid).none();
  if (!none && keypoints.empty())
    throw Error("--pyramid " + pyramid + " needs --keypoints: the keypoints artifact the descriptors were made at");
  if (none && !keypoints.empty()) throw Error("--keypoints is read only with a --pyramid (it is none)");
}

void ValidateStageOptions::check() const {
  if (folds < 2) throw Error("--folds must be at least 2, got " + std::to_string(folds));
}

}  // namespace semloc
