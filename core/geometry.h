// Poses and pinhole cameras.
//
// Frames (docs/dataset_format.md): world is x east, y north, z up (metres);
// vehicle is x forward, y left, z up, origin on the ground below the rig;
// camera is OpenCV's: x right, y down, z forward (optical axis).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace janus {

// A rigid transform target_from_source: p_target = rotation * p_source + translation.
struct Pose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  static Pose FromMatrix(const Eigen::Matrix4d& m);
  Eigen::Matrix4d Matrix() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const {
    return rotation * p + translation;
  }
  Pose operator*(const Pose& other) const;  // Composition: (a_from_b * b_from_c) = a_from_c.
  Pose Inverse() const;
};

// A pinhole camera without distortion.
struct Camera {
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  // Intrinsics, pixels.
  int width = 0;                                    // Image width, pixels.
  int height = 0;                                   // Image height, pixels.

  // A camera of the given size and horizontal field of view (degrees), principal point
  // at the image centre ((w-1)/2, (h-1)/2 would be pixel-centre; we use w/2, h/2: the
  // continuous image centre, pixel (u, v) covers [u, u+1) x [v, v+1)).
  static Camera FromHorizontalFov(int width, int height, double hfov_deg);
  double fx() const { return K(0, 0); }
  double fy() const { return K(1, 1); }
  double cx() const { return K(0, 2); }
  double cy() const { return K(1, 2); }
  // Pixel of a point in the camera frame (z > 0 required).
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_camera) const;
  // Point in the camera frame at planar depth z for a pixel position.
  Eigen::Vector3d Backproject(const Eigen::Vector2d& pixel, double z) const;
};

// A camera mounted on the vehicle.
struct MountedCamera {
  std::string name;                // "front", "rear", "front_right", "rear_right", ...
  Camera camera;
  Pose camera_from_vehicle;        // Extrinsics.
};

// world_from_camera = world_from_vehicle * vehicle_from_camera.
inline Pose WorldFromCamera(const Pose& world_from_vehicle, const Pose& camera_from_vehicle) {
  return world_from_vehicle * camera_from_vehicle.Inverse();
}

// Yaw angle (radians, about world z, 0 = east, counter-clockwise) of a pose's x axis.
double YawOf(const Pose& world_from_vehicle);
// A vehicle pose at position p with yaw, pitch, roll (radians; ZYX order).
Pose VehiclePose(const Eigen::Vector3d& position, double yaw, double pitch = 0,
                 double roll = 0);

}  // namespace janus
