// Camera poses shared by the geometry tests of analysis/ (covisibility, correspondences).
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/geometry.h"

namespace janus::testing_util {

// A camera at `eye` whose optical axis is world +x rotated by `yaw` about z (OpenCV frame:
// x = -y_world, y = -z_world at yaw 0).
inline Pose LookAlongX(const Eigen::Vector3d& eye, double yaw = 0) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(1, 0, 0);
  Pose p;
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R);
  p.translation = eye;
  return p;
}

// Planar depth (ray z = 1) of the world plane {X[axis] = value} for every pixel of a camera:
// 0 where the plane lies behind the camera, along the pixel's ray, or `max_depth_m` or more
// away.
inline cv::Mat PlaneDepth(const Camera& c, const Pose& world_from_camera, int axis, double value,
                          double max_depth_m = std::numeric_limits<double>::infinity()) {
  cv::Mat d(c.height, c.width, CV_32FC1);
  const Eigen::Matrix3d R = world_from_camera.rotation.toRotationMatrix();
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector3d ray_w = R * c.Backproject(Eigen::Vector2d(u + 0.5, v + 0.5), 1.0);
      const double s = (value - world_from_camera.translation[axis]) / ray_w[axis];
      d.at<float>(v, u) = (std::abs(ray_w[axis]) > 1e-9 && s > 0 && s < max_depth_m) ? static_cast<float>(s) : 0.0f;
    }
  return d;
}

}  // namespace janus::testing_util
