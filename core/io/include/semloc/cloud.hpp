#pragma once
// Frames as the stages see them: an organized XYZRGBA cloud (NaN where the
// sensor saw nothing), whether it really carries colour, and the camera.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <memory>
#include <mutex>
#include <string>

#include "semloc/params.hpp"

namespace semloc {

using PointT = pcl::PointXYZRGBA;
using Cloud = pcl::PointCloud<PointT>;
using Normals = pcl::PointCloud<pcl::Normal>;

/// Pinhole intrinsics of the depth camera (Kinect defaults).
/// Pinhole intrinsics of the depth camera (Kinect defaults) for an image of
/// width x height; loadFrame scales them to the cloud's actual size.
struct Camera {
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  int width = 640, height = 480;
  Camera scaledTo(int w, int h) const;
};

/// A "camera" object {fx, fy, cx, cy, width, height} over defaults `c` (keys
/// left out keep them): numbers, fx and fy positive, all finite, width and
/// height whole pixels in 1..1000000, no other key. Errors name `file` and `where`.
Camera cameraFromJson(const Json& j, Camera c, const std::string& file, const std::string& where);
/// The same object, all six keys (manifests, source specs, recipes).
Json cameraJson(const Camera& c);

struct FrameCloud {
  std::string path;       // file it came from, for error messages
  Cloud::ConstPtr cloud;  // organized when height > 1
  bool has_color = false; // the PCD had an rgb or rgba field
  Camera camera;          // scaled to the cloud's width/height
  /// computeNormals' memo (semloc/normals.hpp): the last normals computed for
  /// this frame and the parameters they were computed with, so that a
  /// detector and a feature of one frame with the same normal parameters
  /// (harris3d + any feature, by default) compute them once. Shared by copies.
  struct NormalsMemo {
    std::mutex m;
    std::string key;
    std::shared_ptr<const Normals> normals;
  };
  std::shared_ptr<NormalsMemo> normals_memo = std::make_shared<NormalsMemo>();
};

/// Load a frame: a PCD (ascii, binary or binary_compressed; rgb or rgba or no
/// colour), or an image frame's source spec (semloc/rgbd.hpp; its own camera
/// is used, not `camera`). Throws semloc::Error naming the file when it is
/// missing, unreadable or empty.
FrameCloud loadFrame(const std::string& path, const Camera& camera = {});

/// Number of finite points.
std::size_t countFinite(const Cloud& cloud);

}  // namespace semloc
