#pragma once
// PclFeature: the Feature plug-in around a PCL local-feature estimator with
// the pcl::FeatureFromNormals interface (FPFH, PFH, PFHRGB, SHOT, Color-SHOT).
// Parameters radius, surface_voxel and min_neighbours; computeLocalFeature
// (feature_support.hpp) does the work. Such a feature is one registration
// (core/plugins/src/features_pcl.cpp):
//
//   SEMLOC_REGISTER(Feature, {semloc::pclFeature(
//       "fpfh", "Fast Point Feature Histogram (...), 33 bins",
//       {"radius", 0.05, "support radius in metres"}, /*needs_color=*/false,
//       [] { return pcl::FPFHEstimationOMP<semloc::PointT, pcl::Normal, pcl::FPFHSignature33>(1); })})
//
// The lambda makes the estimator (one per compute() call: PCL estimators keep
// working state in members) with its own options set, OMP ones with 1 thread.
// dim() is the signature's descriptorSize(); its values are its `histogram`
// or `descriptor` array.
//
// A feature that semloc also implements itself (fpfh, pfh, pfhrgb: see
// semloc/pair_features.hpp) passes that function as `native`: the feature
// then has a parameter backend = native (the default) | pcl, and the PCL
// estimator stays available for comparison.
#include <pcl/features/feature.h>

#include <memory>
#include <string>
#include <type_traits>
#include <utility>

#include "semloc/feature_support.hpp"
#include "semloc/params.hpp"
#include "semloc/plugins.hpp"
#include "semloc/registry.hpp"

namespace semloc {

namespace detail {
// The PointOutT of a FeatureFromNormals estimator (deduced through its base).
template <class In, class N, class Out>
Out pclSignatureOf(const pcl::FeatureFromNormals<In, N, Out>&);

// The descriptor floats of a PCL signature: its `histogram` or `descriptor`
// array, of descriptorSize() floats.
template <class Signature>
const float* pclDescriptorValues(const Signature& s) {
  if constexpr (requires { s.histogram; }) {
    static_assert(std::extent_v<decltype(Signature::histogram)> == Signature::descriptorSize());
    return s.histogram;
  } else {
    static_assert(std::extent_v<decltype(Signature::descriptor)> == Signature::descriptorSize());
    return s.descriptor;
  }
}
}  // namespace detail

/// semloc's own implementation of a PCL feature: same descriptors (within
/// 1e-5), same dropped keypoints. Arguments: input, radius, surface voxel,
/// min_neighbours.
using NativeFeatureFn = FeatureOutput (*)(const FeatureInput&, double, double, long long);

template <class MakeEstimator>
class PclFeature final : public Feature {
 public:
  using Estimator = std::invoke_result_t<const MakeEstimator&>;
  using Signature = decltype(detail::pclSignatureOf(std::declval<const Estimator&>()));

  PclFeature(const Params& p, const std::string& name, bool needs_color, MakeEstimator make,
             NativeFeatureFn native)
      : radius_(checkedPositive(p, "radius", "feature " + name)),
        voxel_(p.num("surface_voxel")),
        min_nn_(p.integer("min_neighbours")),
        needs_color_(needs_color),
        make_(std::move(make)),
        native_(native && nativeBackend(p, "feature " + name) ? native : nullptr) {}

  int dim() const override { return Signature::descriptorSize(); }
  bool needsColor() const override { return needs_color_; }

  FeatureOutput compute(const FeatureInput& in) const override {
    if (native_) return native_(in, radius_, voxel_, min_nn_);
    return computeLocalFeature<MakeEstimator, Signature>(
        make_, in, dim(), radius_, voxel_, min_nn_, [](const Signature& s) { return detail::pclDescriptorValues(s); });
  }

 private:
  double radius_, voxel_;
  long long min_nn_;
  bool needs_color_;
  MakeEstimator make_;
  NativeFeatureFn native_;
};

/// The registration of a PclFeature: `name`, `summary`, the spec of its
/// "radius" parameter (then surfaceVoxelSpec(), minNeighboursSpec()), and
/// make_estimator, a callable returning the configured PCL estimator; and
/// optionally semloc's own implementation (then also backendSpec()).
template <class MakeEstimator>
PluginInfo<Feature> pclFeature(std::string name, std::string summary, ParamSpec radius, bool needs_color,
                               MakeEstimator make_estimator, NativeFeatureFn native = nullptr) {
  using F = PclFeature<MakeEstimator>;
  auto make = [name, needs_color, make_estimator, native](const Params& p) -> std::unique_ptr<Feature> {
    return std::make_unique<F>(p, name, needs_color, make_estimator, native);
  };
  ParamSpecs specs{std::move(radius), surfaceVoxelSpec(), minNeighboursSpec()};
  if (native) specs.push_back(backendSpec());
  return {std::move(name), std::move(summary), std::move(specs), std::move(make)};
}

}  // namespace semloc
