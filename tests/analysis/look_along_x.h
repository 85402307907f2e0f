// Camera poses shared by the geometry tests of analysis/ (covisibility, correspondences).
#pragma once

#include <Eigen/Geometry>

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

}  // namespace janus::testing_util
