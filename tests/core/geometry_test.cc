#include "core/geometry.h"

#include <gtest/gtest.h>

namespace janus {
namespace {

TEST(Geometry, ComposeAndInvert) {
  const Pose a = VehiclePose({1, 2, 3}, 0.7, 0.1, -0.2);
  const Pose b = VehiclePose({-4, 0.5, 1}, -1.2, 0.0, 0.3);
  const Eigen::Vector3d p(0.3, -2, 5);
  EXPECT_TRUE(((a * b) * p).isApprox(a * (b * p), 1e-12));
  EXPECT_TRUE((a.Inverse() * (a * p)).isApprox(p, 1e-12));
  EXPECT_NEAR(YawOf(VehiclePose({0, 0, 0}, 0.7)), 0.7, 1e-12);
}

TEST(Geometry, ProjectBackprojectAndFov) {
  const Camera c = Camera::FromHorizontalFov(640, 480, 90.0);
  EXPECT_NEAR(c.fx(), 320.0, 1e-9);  // tan(45 deg) = 1
  const Eigen::Vector3d p(1.5, -0.7, 12.0);
  const Eigen::Vector2d px = c.Project(p);
  EXPECT_TRUE(c.Backproject(px, 12.0).isApprox(p, 1e-12));
  // A point on the edge of the horizontal field of view lands on the image border.
  EXPECT_NEAR(c.Project({10.0, 0.0, 10.0}).x(), 640.0, 1e-9);
}

}  // namespace
}  // namespace janus
