#include "core/geometry.h"

#include <cmath>

namespace janus {

Pose Pose::FromMatrix(const Eigen::Matrix4d& m) {
  Pose p;
  p.rotation = Eigen::Quaterniond(m.block<3, 3>(0, 0)).normalized();
  p.translation = m.block<3, 1>(0, 3);
  return p;
}

Eigen::Matrix4d Pose::Matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = rotation.toRotationMatrix();
  m.block<3, 1>(0, 3) = translation;
  return m;
}

Pose Pose::operator*(const Pose& other) const {
  Pose p;
  p.rotation = (rotation * other.rotation).normalized();
  p.translation = rotation * other.translation + translation;
  return p;
}

Pose Pose::Inverse() const {
  Pose p;
  p.rotation = rotation.conjugate();
  p.translation = -(p.rotation * translation);
  return p;
}

Camera Camera::FromHorizontalFov(int width, int height, double hfov_deg) {
  Camera c;
  c.width = width;
  c.height = height;
  const double f = 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
  c.K << f, 0, 0.5 * width, 0, f, 0.5 * height, 0, 0, 1;
  return c;
}

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& p) const {
  return {fx() * p.x() / p.z() + cx(), fy() * p.y() / p.z() + cy()};
}

Eigen::Vector3d Camera::Backproject(const Eigen::Vector2d& px, double z) const {
  return {(px.x() - cx()) / fx() * z, (px.y() - cy()) / fy() * z, z};
}

double YawOf(const Pose& world_from_vehicle) {
  const Eigen::Vector3d x = world_from_vehicle.rotation * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

Pose VehiclePose(const Eigen::Vector3d& position, double yaw, double pitch, double roll) {
  Pose p;
  p.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  p.translation = position;
  return p;
}

}  // namespace janus
