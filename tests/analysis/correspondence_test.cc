// Cell correspondences against hand-projected points: planes with closed-form depth maps,
// a camera pair 180 degrees apart, an occluder that must remove exactly its cells.
#include <limits>
#include <set>

#include <gtest/gtest.h>

#include "analysis/correspondence.h"
#include "core/error.h"
#include "tests/analysis/look_along_x.h"

namespace janus {
namespace {

using testing_util::LookAlongX;

// Depth map of the plane y = wall_y (world; a facade beside the street) for any camera.
cv::Mat FacadeDepth(const Camera& c, const Pose& world_from_camera, double wall_y) {
  return testing_util::PlaneDepth(c, world_from_camera, 1, wall_y, 500);
}

class CorrespondenceTest : public ::testing::Test {
 protected:
  Camera cam_ = Camera::FromHorizontalFov(160, 128, 65);
  // A front camera at the origin looking along +x and a rear camera 30 m ahead looking
  // back along -x (the paper's opposing pair); a facade at y = 6 m on their left/right.
  Pose front_ = LookAlongX({0, 0, 1.6});
  Pose rear_ = LookAlongX({30, 0, 1.6}, M_PI);
  CovisibilityView A() const { return {FacadeDepth(cam_, front_, 6), cam_, front_}; }
  CovisibilityView B() const { return {FacadeDepth(cam_, rear_, 6), cam_, rear_}; }
};

TEST_F(CorrespondenceTest, OpposingViewsMatchHandProjectedPoints) {
  CorrespondenceOptions o;
  o.stride = 16;
  const CorrespondenceResult r = CellCorrespondences(A(), B(), o);
  EXPECT_EQ(r.cols_a, 10);
  EXPECT_EQ(r.rows_a, 8);
  ASSERT_GT(r.matches.size(), 5u);
  const Eigen::Matrix3d Ra = front_.rotation.toRotationMatrix();
  for (const Correspondence& c : r.matches) {
    // By hand: the ray through pixel_a hits the facade y = 6; that world point projected
    // through B's pose and intrinsics.
    const Eigen::Vector3d ray = Ra * cam_.Backproject(c.pixel_a, 1.0);
    const double s = (6 - front_.translation.y()) / ray.y();
    const Eigen::Vector3d X = front_.translation + s * ray;
    EXPECT_NEAR(X.y(), 6.0, 1e-9);
    const Eigen::Vector3d xb = rear_.Inverse() * X;
    ASSERT_GT(xb.z(), 0);
    const Eigen::Vector2d pb(cam_.fx() * xb.x() / xb.z() + cam_.cx(), cam_.fy() * xb.y() / xb.z() + cam_.cy());
    // Depth maps are float32 (relative precision ~6e-8 of tens of metres): 1e-4 px.
    EXPECT_NEAR(c.pixel_b.x(), pb.x(), 1e-4);
    EXPECT_NEAR(c.pixel_b.y(), pb.y(), 1e-4);
    EXPECT_NEAR(c.depth_b, xb.z(), 1e-5 * xb.z());
    EXPECT_NEAR(c.depth_a, s, 1e-3 * s);
    EXPECT_EQ(c.cell_b, static_cast<int>(pb.y() / 16) * 10 + static_cast<int>(pb.x() / 16));
    // The facade is on A's left (u small) and on B's right (u large): opposing views swap halves.
    EXPECT_LT(c.pixel_a.x(), 80);
    EXPECT_GT(c.pixel_b.x(), 80);
  }
  EXPECT_EQ(r.sampled, static_cast<long>(r.matches.size()) + r.outside + r.occluded);
}

TEST_F(CorrespondenceTest, OccludedPointsAreDropped) {
  CorrespondenceOptions o;
  const CorrespondenceResult clear = CellCorrespondences(A(), B(), o);
  ASSERT_GT(clear.matches.size(), 4u);
  // An occluder 2 m in front of B over the columns of B where the first half of the clear
  // matches land: exactly those must go, the others must stay.
  CovisibilityView b = B();
  const int split = static_cast<int>(clear.matches.size()) / 2;
  std::set<int> blocked_cells;
  for (int i = 0; i < split; ++i) blocked_cells.insert(clear.matches[i].cell_b);
  int expected_dropped = 0;
  for (const auto& m : clear.matches) expected_dropped += blocked_cells.count(m.cell_b) > 0;
  for (int v = 0; v < b.depth.rows; ++v)
    for (int u = 0; u < b.depth.cols; ++u)
      if (blocked_cells.count((v / 16) * clear.cols_b + u / 16)) b.depth.at<float>(v, u) = 2.0f;
  const CorrespondenceResult r = CellCorrespondences(A(), b, o);
  EXPECT_EQ(static_cast<int>(r.matches.size()), static_cast<int>(clear.matches.size()) - expected_dropped);
  EXPECT_EQ(r.occluded - clear.occluded, expected_dropped);
  for (const auto& m : r.matches) EXPECT_EQ(blocked_cells.count(m.cell_b), 0u);
}

TEST_F(CorrespondenceTest, SameViewMapsEveryCellToItself) {
  const CorrespondenceResult r = CellCorrespondences(A(), A());
  ASSERT_GT(r.matches.size(), 0u);
  EXPECT_EQ(r.outside + r.occluded, 0);
  for (const auto& m : r.matches) {
    EXPECT_EQ(m.cell_a, m.cell_b);
    EXPECT_NEAR((m.pixel_a - m.pixel_b).norm(), 0, 1e-6);
  }
}

TEST_F(CorrespondenceTest, CamerasLookingApartShareNothing) {
  // B behind A looking the other way (backs to each other): every point is behind B or outside.
  const Pose away = LookAlongX({-5, 0, 1.6}, M_PI);
  const CorrespondenceResult r = CellCorrespondences(A(), {FacadeDepth(cam_, away, 6), cam_, away});
  EXPECT_EQ(r.matches.size(), 0u);
  EXPECT_EQ(r.outside, r.sampled);
}

TEST_F(CorrespondenceTest, BadDepthIsInputError) {
  CovisibilityView a = A();
  a.depth.at<float>(8, 8) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(CellCorrespondences(a, B()), InputError);
  CovisibilityView small = B();
  small.depth = cv::Mat(10, 10, CV_32FC1, cv::Scalar(1));
  EXPECT_THROW(CellCorrespondences(A(), small), InputError);
}

}  // namespace
}  // namespace janus
