// Feature "esf": Ensemble of Shape Functions, the global 640-bin descriptor
// (one per frame, keypoints ignored), computed by semloc::computeEsf: PCL's
// algorithm with NaN points removed and a seeded generator (deterministic).
#include "semloc/error.hpp"
#include "semloc/esf.hpp"
#include "semloc/plugins.hpp"

namespace semloc {
namespace {

class EsfFeature final : public Feature {
 public:
  explicit EsfFeature(const Params& p) {
    const auto seed = p.integer("seed");
    const auto samples = p.integer("samples");
    if (seed < 0) throw Error("feature esf: parameter seed must be >= 0");
    if (samples < 1 || samples > 100000000) throw Error("feature esf: parameter samples must be in [1, 1e8]");
    opt_.seed = static_cast<std::uint64_t>(seed);
    opt_.samples = static_cast<std::uint32_t>(samples);
  }

  int dim() const override { return kEsfDim; }
  bool isGlobal() const override { return true; }
  bool needsNormals() const override { return false; }

  FeatureOutput compute(const FeatureInput& in) const override {
    FeatureOutput out;
    auto h = computeEsf(*in.frame.cloud, opt_);
    if (h.size() != static_cast<std::size_t>(kEsfDim)) {
      out.dropped = 1;  // fewer than 3 finite points, or a degenerate cloud
      return out;
    }
    out.values = std::move(h);
    out.keypoint.push_back(-1);
    return out;
  }

 private:
  EsfOptions opt_;
};

}  // namespace
}  // namespace semloc

SEMLOC_REGISTER(Feature, {"esf",
                          "Ensemble of Shape Functions, global 640-bin descriptor per frame (PCL's algorithm, "
                          "NaN-free, seeded: deterministic)",
                          {{"seed", 0, "seed of the point-triple sampler"},
                           {"samples", 20000, "point triples sampled (PCL: 20000)"}},
                          [](const semloc::Params& p) -> std::unique_ptr<semloc::Feature> {
                            return std::make_unique<semloc::EsfFeature>(p);
                          }})
