#include "semloc/stage_options.hpp"

#include "semloc/error.hpp"

namespace semloc {

void TrainStageOptions::check() const {
  if (calibration_folds == 1) throw Error("--calibration-folds must be 0 (none) or at least 2, got 1");
}

void ValidateStageOptions::check() const {
  if (folds < 2) throw Error("--folds must be at least 2, got " + std::to_string(folds));
}

}  // namespace semloc
