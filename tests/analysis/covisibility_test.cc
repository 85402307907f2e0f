// Covisibility against analytic geometry: depth maps of planes computed in closed form.
#include <gtest/gtest.h>

#include "analysis/covisibility.h"
#include "analysis/ground_truth.h"
#include "tests/test_util.h"
#include "core/error.h"
#include "tests/analysis/look_along_x.h"

namespace janus {
namespace {

using testing_util::LookAlongX;

// Depth map of the plane x = wall_x (world) for any camera.
cv::Mat WallDepth(const Camera& c, const Pose& world_from_camera, double wall_x) {
  return testing_util::PlaneDepth(c, world_from_camera, 0, wall_x);
}

class CovisibilityTest : public ::testing::Test {
 protected:
  Camera cam_ = Camera::FromHorizontalFov(160, 120, 65);
};

TEST_F(CovisibilityTest, SameViewIsFullyCovisible) {
  const Pose p = LookAlongX({0, 0, 1.6});
  CovisibilityView a{WallDepth(cam_, p, 20), cam_, p};
  const CovisibilityResult r = Covisibility(a, a);
  EXPECT_EQ(r.valid, 160 * 120);
  EXPECT_DOUBLE_EQ(r.fraction, 1.0);
}

TEST_F(CovisibilityTest, ApproachingAWallKeepsTheAreaRatio) {
  // A at 20 m from a frontal wall, B at 15 m on the same axis: B sees the central
  // (15/20)^2 of A's wall area; conversely all of B's pixels are seen by A.
  const Pose pa = LookAlongX({0, 0, 1.6}), pb = LookAlongX({5, 0, 1.6});
  CovisibilityView a{WallDepth(cam_, pa, 20), cam_, pa};
  CovisibilityView b{WallDepth(cam_, pb, 20), cam_, pb};
  EXPECT_NEAR(Covisibility(a, b).fraction, (15.0 / 20.0) * (15.0 / 20.0), 0.02);
  EXPECT_NEAR(Covisibility(b, a).fraction, 1.0, 1e-9);
}

TEST_F(CovisibilityTest, OpposingCamerasOfOneWallDoNotOverlap) {
  // B looks away from the wall: nothing of A's wall is in front of B.
  const Pose pa = LookAlongX({0, 0, 1.6}), pb = LookAlongX({0, 0, 1.6}, M_PI);
  CovisibilityView a{WallDepth(cam_, pa, 20), cam_, pa};
  CovisibilityView b{WallDepth(cam_, pb, -20), cam_, pb};
  const CovisibilityResult r = Covisibility(a, b);
  EXPECT_EQ(r.visible, 0);
  EXPECT_EQ(r.outside, r.valid);
}

TEST_F(CovisibilityTest, OccluderInBFailsTheDepthTest) {
  // B's depth map shows an occluder at 10 m over its left half: the wall behind it there is
  // not visible from B.
  const Pose p = LookAlongX({0, 0, 1.6});
  CovisibilityView a{WallDepth(cam_, p, 20), cam_, p};
  CovisibilityView b{WallDepth(cam_, p, 20), cam_, p};
  b.depth.colRange(0, 80).setTo(10.0f);
  const CovisibilityResult r = Covisibility(a, b);
  EXPECT_DOUBLE_EQ(r.fraction, 0.5);
  EXPECT_EQ(r.occluded, 80 * 120);
}

TEST_F(CovisibilityTest, SkyPixelsAreNotCounted) {
  const Pose p = LookAlongX({0, 0, 1.6});
  CovisibilityView a{WallDepth(cam_, p, 20), cam_, p};
  a.depth.rowRange(0, 30).setTo(0.0f);
  const CovisibilityResult r = Covisibility(a, a);
  EXPECT_EQ(r.valid, 90 * 160);
  EXPECT_DOUBLE_EQ(r.fraction, 1.0);
}

TEST_F(CovisibilityTest, BadDepthIsInputError) {
  const Pose p = LookAlongX({0, 0, 1.6});
  CovisibilityView a{WallDepth(cam_, p, 20), cam_, p};
  CovisibilityView bad = a;
  bad.depth = a.depth.clone();
  bad.depth.at<float>(3, 4) = std::nanf("");
  EXPECT_THROW(Covisibility(bad, a), InputError);
  CovisibilityView small{cv::Mat(10, 10, CV_32FC1, cv::Scalar(1.0f)), cam_, p};
  EXPECT_THROW(Covisibility(a, small), InputError);
}

}  // namespace
}  // namespace janus

// Ground truth from covisibility: three reference cameras side by side (y = -6, 0, +6 m)
// facing a wall 20 m ahead; a query at y = 0 sees its whole view only from the middle one.
namespace janus {
namespace {

TEST(CovisibilityGroundTruth, PicksTheFrameThatSeesMostOfTheQuery) {
  testing_util::TempDir tmp;
  DatasetWriter w(tmp.path());
  DatasetInfo info;
  info.traverses = {"ref", "query"};
  w.WriteInfo(info);
  MountedCamera cam;
  cam.name = "front";
  cam.camera = Camera::FromHorizontalFov(64, 48, 60);
  Eigen::Matrix3d camera_from_vehicle;  // camera z = vehicle x, camera x = -vehicle y.
  camera_from_vehicle << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  cam.camera_from_vehicle.rotation = Eigen::Quaterniond(camera_from_vehicle);
  const cv::Mat wall(48, 64, CV_32FC1, cv::Scalar(20.0f));
  auto write = [&](const std::string& name, const std::vector<double>& ys) {
    TraverseInfo t;
    t.name = name;
    t.num_frames = static_cast<int>(ys.size());
    t.cameras = {"front"};
    w.WriteTraverse(t);
    std::vector<FramePose> poses;
    for (size_t i = 0; i < ys.size(); ++i) {
      FramePose p;
      p.frame = static_cast<int>(i);
      p.world_from_vehicle = VehiclePose({0, ys[i], 0}, 0);
      poses.push_back(p);
      w.WriteDepth(name, "front", static_cast<int>(i), wall);
    }
    w.WritePoses(name, poses);
    w.WriteCalib(name, cam);
  };
  write("ref", {-6, 0, 6});
  write("query", {0, 500});
  const Dataset d = Dataset::Open(tmp.path());
  CovisibilityGroundTruthOptions o;
  o.covisibility.stride = 1;
  const GroundTruth gt = GroundTruthFromCovisibility(d, "ref", "front", "query", "front", o);
  EXPECT_EQ(gt.source, "covisibility");
  ASSERT_EQ(gt.num_queries(), 2);
  EXPECT_EQ(gt.correct[0], std::vector<int>{1});
  EXPECT_TRUE(gt.correct[1].empty());  // No reference within the search radius.
  EXPECT_TRUE(gt.IsCorrect(0, 1, 0));
  EXPECT_FALSE(gt.IsCorrect(0, 0, 5));   // 6 m away.
  EXPECT_TRUE(gt.IsCorrect(0, 0, 6));
  EXPECT_FALSE(gt.IsCorrect(1, 1, 60));  // A query without a correct frame is always wrong.
  o.min_fraction = 1.01;
  EXPECT_THROW(GroundTruthFromCovisibility(d, "ref", "front", "query", "front", o), InputError);
}

}  // namespace
}  // namespace janus
