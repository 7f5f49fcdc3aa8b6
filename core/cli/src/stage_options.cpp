#include "semloc/stage_options.hpp"

#include <cmath>
#include <sstream>
#include <utility>

#include "semloc/error.hpp"
#include "semloc/pipeline.hpp"
#include "semloc/validation.hpp"

namespace semloc {

void TrainStageOptions::check() const {
  if (calibration_folds == 1) throw Error("--calibration-folds must be 0 (none) or at least 2, got 1");
  (void)fusionWeightGrid();
}


std::vector<double> TrainStageOptions::fusionWeightGrid() const { return parseGrid(fusion_weights, "train", "--fusion-weights"); }

std::vector<double> FuseStageOptions::weightGrid() const { return parseGrid(weights, "fuse", "--weights"); }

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

std::optional<GmmOptions> ClusterStageOptions::gmmOptions() const {
  if (!gmm) return std::nullopt;
  GmmOptions g;
  if (gmm_iterations) g.max_iterations = *gmm_iterations;
  if (gmm_tolerance) g.tolerance = *gmm_tolerance;
  if (gmm_variance_floor) g.variance_floor = *gmm_variance_floor;
  return g;
}

Json ClusterStageOptions::gmmRecord() const {
  const auto g = gmmOptions();
  if (!g) return Json::object();
  return {{"gmm", {{"iterations", g->max_iterations}, {"tolerance", g->tolerance}, {"variance_floor", g->variance_floor}}}};
}

void ClusterStageOptions::check() const {
  if (!gmm) {
    for (const auto& [set, flag] : {std::pair{gmm_iterations.has_value(), "--gmm-iterations"},
                                   std::pair{gmm_tolerance.has_value(), "--gmm-tolerance"},
                                   std::pair{gmm_variance_floor.has_value(), "--gmm-variance-floor"}})
      if (set) throw Error(std::string(flag) + " needs --gmm");
    return;
  }
  if (gmm_tolerance && !(*gmm_tolerance >= 0 && std::isfinite(*gmm_tolerance)))
    throw Error("--gmm-tolerance must be >= 0, got " + std::to_string(*gmm_tolerance));
  if (gmm_variance_floor && !(*gmm_variance_floor > 0 && std::isfinite(*gmm_variance_floor)))
    throw Error("--gmm-variance-floor must be > 0, got " + std::to_string(*gmm_variance_floor));
}

}  // namespace semloc
