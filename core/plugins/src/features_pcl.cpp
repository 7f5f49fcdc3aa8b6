// The PCL local features: one PclFeature (semloc/pcl_feature.hpp) per PCL
// FeatureFromNormals estimator, at the keypoints over the frame's search
// surface. Another such estimator is one more registration here.
#include <pcl/features/fpfh_omp.h>
#include <pcl/features/pfh.h>
#include <pcl/features/pfhrgb.h>
#include <pcl/features/shot_omp.h>

#include "semloc/pair_features.hpp"
#include "semloc/pcl_feature.hpp"
#include "semloc/shot.hpp"

using semloc::PointT;

// "fpfh": Fast Point Feature Histograms, 33 bins: semloc's own (the default)
// or pcl::FPFHEstimationOMP with one thread (backend=pcl).
SEMLOC_REGISTER(Feature, {semloc::pclFeature(
                             "fpfh",
                             "Fast Point Feature Histogram, 33 bins (semloc's own = pcl::FPFHEstimation's "
                             "numbers; backend=pcl: pcl::FPFHEstimationOMP, 1 thread)",
                             {"radius", 0.05, "support radius in metres"}, /*needs_color=*/false,
                             [] { return pcl::FPFHEstimationOMP<PointT, pcl::Normal, pcl::FPFHSignature33>(1); },
                             &semloc::nativeFpfh)})

// "pfh": Point Feature Histograms, 125 bins: semloc's own or (backend=pcl)
// pcl::PFHEstimation. Its cost grows with the square of the neighbourhood:
// surface_voxel bounds it.
SEMLOC_REGISTER(Feature, {semloc::pclFeature(
                             "pfh",
                             "Point Feature Histogram, 125 bins (semloc's own = pcl::PFHEstimation's numbers; "
                             "backend=pcl: pcl::PFHEstimation)",
                             {"radius", 0.05, "support radius in metres"}, /*needs_color=*/false,
                             [] { return pcl::PFHEstimation<PointT, pcl::Normal, pcl::PFHSignature125>(); },
                             &semloc::nativePfh)})

// "pfhrgb": PFH with colour ratios, 250 bins: 125 geometric + 125 colour;
// semloc's own or (backend=pcl) pcl::PFHRGBEstimation. PCL writes zeros for
// an empty neighbourhood; those keypoints are dropped (min_neighbours).
SEMLOC_REGISTER(Feature, {semloc::pclFeature(
                             "pfhrgb",
                             "PFH with RGB colour ratios, 250 bins (semloc's own = pcl::PFHRGBEstimation's "
                             "numbers; backend=pcl: pcl::PFHRGBEstimation)",
                             {"radius", 0.05, "support radius in metres"}, /*needs_color=*/true,
                             [] { return pcl::PFHRGBEstimation<PointT, pcl::Normal, pcl::PFHRGBSignature250>(); },
                             &semloc::nativePfhrgb)})

// "shot": Signature of Histograms of OrienTations, 352 bins, with its local
// reference frame (SHOTLocalReferenceFrameEstimation) of the same radius:
// semloc's own (the default, semloc/shot.hpp) or pcl::SHOTEstimationOMP with
// one thread (backend=pcl). PCL leaves NaN where the local reference frame
// cannot be built: those descriptors are dropped.
SEMLOC_REGISTER(Feature, {semloc::pclFeature(
                             "shot",
                             "SHOT, 352 bins; local reference frame of the same radius (semloc's own = "
                             "pcl::SHOTEstimation's numbers; backend=pcl: pcl::SHOTEstimationOMP, 1 thread)",
                             {"radius", 0.08, "support radius in metres (also the local reference frame's)"},
                             /*needs_color=*/false,
                             [] {
                               return pcl::SHOTEstimationOMP<PointT, pcl::Normal, pcl::SHOT352, pcl::ReferenceFrame>(1);
                             },
                             &semloc::nativeShot)})

// "shotcolor": Color-SHOT, 1344 bins: 352 shape + 992 CIELab colour; semloc's
// own or (backend=pcl) pcl::SHOTColorEstimationOMP with one thread. Dropped
// where the local reference frame fails (NaN), like shot.
SEMLOC_REGISTER(Feature, {semloc::pclFeature(
                             "shotcolor",
                             "Color-SHOT, 1344 bins (shape + CIELab colour) (semloc's own = "
                             "pcl::SHOTColorEstimation's numbers; backend=pcl: pcl::SHOTColorEstimationOMP, 1 thread)",
                             {"radius", 0.08, "support radius in metres (also the local reference frame's)"},
                             /*needs_color=*/true,
                             [] {
                               return pcl::SHOTColorEstimationOMP<PointT, pcl::Normal, pcl::SHOT1344,
                                                                  pcl::ReferenceFrame>(
                                   /*describe_shape=*/true, /*describe_color=*/true, /*nr_threads=*/1);
                             },
                             &semloc::nativeShotColor)})
