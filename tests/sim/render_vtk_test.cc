// The VTK renderer against analytic geometry on hand-built scenes.
#include <gtest/gtest.h>

#include <set>

#include "core/dataset.h"
#include "sim/render/backends.h"
#include "sim/render/renderer.h"
#include "sim/render/vtk/vtk_renderer.h"
#include "tests/sim/render_test_util.h"

namespace janus::sim {
namespace {

using testing_util::Box;
using testing_util::Ground;
using testing_util::LookAlongX;

class RenderVtkTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    testing_util::EnsureDisplay();
    RegisterBuiltinRenderers();
  }
  Camera camera_ = Camera::FromHorizontalFov(160, 120, 65);
};

Appearance Overcast() { return Appearance::FromParams({{"sensor_noise_sigma", 0.0}}); }

TEST_F(RenderVtkTest, ProjectionMatrixReproducesK) {
  Camera c = camera_;
  c.K(0, 2) = 77.3;
  c.K(1, 2) = 61.9;
  c.K(1, 1) = c.K(0, 0) * 1.02;
  const Eigen::Matrix4d P = ProjectionFromK(c, 0.25, 600);
  for (const Eigen::Vector3d& pc : {Eigen::Vector3d(1, 2, 10), Eigen::Vector3d(-3, 0.5, 4)}) {
    // OpenCV camera -> VTK view coordinates: (x, -y, -z).
    const Eigen::Vector4d clip = P * Eigen::Vector4d(pc.x(), -pc.y(), -pc.z(), 1);
    const double u = (clip.x() / clip.w() + 1) * 0.5 * c.width;
    const double v = (1 - clip.y() / clip.w()) * 0.5 * c.height;
    const Eigen::Vector2d expected = c.Project(pc);
    EXPECT_NEAR(u, expected.x(), 1e-9);
    EXPECT_NEAR(v, expected.y(), 1e-9);
    const double zb = 0.5 * (clip.z() / clip.w() + 1);
    EXPECT_NEAR(LinearDepth(zb, 0.25, 600), pc.z(), 1e-9);
  }
}

TEST_F(RenderVtkTest, WallDepthIsExact) {
  Scene scene;
  scene.seed = 3;
  // A wall whose front face is the plane x = 20, covering the whole view.
  scene.objects.push_back(Box(1, kBuilding, {20.5, 0, 10}, {1, 400, 40}, "brick"));
  auto r = CreateRenderer("vtk");
  r->SetScene(scene, Overcast());
  const RenderResult out = r->Render(camera_, LookAlongX({0, 0, 1.6}), 1);
  ASSERT_EQ(out.depth.type(), CV_32FC1);
  ASSERT_EQ(out.rgb.type(), CV_8UC3);
  ASSERT_EQ(out.labels.type(), CV_8UC1);
  int n = 0;
  for (int v = 0; v < out.depth.rows; ++v)
    for (int u = 0; u < out.depth.cols; ++u) {
      ASSERT_EQ(out.labels.at<uint8_t>(v, u), kBuilding) << u << "," << v;
      ASSERT_NEAR(out.depth.at<float>(v, u), 20.0, 20.0 * 1e-3) << u << "," << v;
      ++n;
    }
  EXPECT_EQ(n, 160 * 120);
}

// Labels travel in the alpha channel of the one render pass (blending off): the class id
// must not change a single colour. Same wall, the two ends of the id + 1 encoding (0 and
// 254), identical rgb; every label exact.
TEST_F(RenderVtkTest, ClassIdDoesNotChangeColours) {
  cv::Mat rgb[2];
  const int ids[2] = {0, 254};
  for (int k = 0; k < 2; ++k) {
    Scene scene;
    scene.seed = 3;
    scene.objects.push_back(Box(1, ids[k], {20.5, 0, 10}, {1, 40, 40}, "brick"));
    scene.objects.push_back(Ground(2, kRoad, 200, "asphalt"));
    auto r = CreateRenderer("vtk");
    r->SetScene(scene, Overcast());
    const RenderResult out = r->Render(camera_, LookAlongX({0, 0, 1.6}), 1);
    rgb[k] = out.rgb;
    int wall = 0;
    for (int v = 0; v < out.labels.rows; ++v)
      for (int u = 0; u < out.labels.cols; ++u) {
        const int l = out.labels.at<uint8_t>(v, u);
        ASSERT_TRUE(l == ids[k] || l == kRoad || l == kSky) << "id " << l << " at " << u << "," << v;
        wall += l == ids[k];
      }
    EXPECT_GT(wall, 160 * 40);
  }
  EXPECT_EQ(cv::norm(rgb[0], rgb[1], cv::NORM_INF), 0);
  // Not black or washed out (blending against the background would change it).
  const cv::Scalar mean = cv::mean(rgb[0]);
  EXPECT_GT(mean[0] + mean[1] + mean[2], 3 * 30.0);
  EXPECT_LT(mean[0] + mean[1] + mean[2], 3 * 240.0);
}

TEST_F(RenderVtkTest, GroundPlaneDepthIsExact) {
  Scene scene;
  scene.objects.push_back(Ground(1, kRoad, 300, "asphalt"));
  auto r = CreateRenderer("vtk");
  r->SetScene(scene, Overcast());
  const double height = 1.6;
  const RenderResult out = r->Render(camera_, LookAlongX({0, 0, height}), 1);
  int checked = 0;
  for (int v = 0; v < out.depth.rows; ++v) {
    const double ray_y = (v + 0.5 - camera_.cy()) / camera_.fy();
    // Ground hit at planar depth z = height / ray_y (for rows below the horizon).
    const double z = ray_y > 0 ? height / ray_y : 0.0;
    for (int u = 0; u < out.depth.cols; ++u) {
      const float d = out.depth.at<float>(v, u);
      const uint8_t l = out.labels.at<uint8_t>(v, u);
      if (z > 0 && z < 250) {  // Inside the 300 m ground square and the far clip.
        ASSERT_EQ(l, kRoad) << u << "," << v;
        ASSERT_NEAR(d, z, z * 1e-3) << u << "," << v;
        ++checked;
      } else if (ray_y <= 0) {
        ASSERT_EQ(l, kSky) << u << "," << v;
        ASSERT_EQ(d, 0.0f) << u << "," << v;
      }
    }
  }
  EXPECT_GT(checked, 160 * 50);
}

TEST_F(RenderVtkTest, BoxFootprintMatchesProjection) {
  // A 2 m cube 15 m ahead, 1 m to the left: its front face projects to a known rectangle.
  Scene scene;
  scene.objects.push_back(Box(1, kCar, {16, 1, 1.6}, {2, 2, 2}, "car_paint"));
  auto r = CreateRenderer("vtk");
  r->SetScene(scene, Overcast());
  const Pose world_from_camera = LookAlongX({0, 0, 1.6});
  const RenderResult out = r->Render(camera_, world_from_camera, 1);
  const Pose camera_from_world = world_from_camera.Inverse();
  const Eigen::Vector2d a = camera_.Project(camera_from_world * Eigen::Vector3d(15, 2, 2.6));
  const Eigen::Vector2d b = camera_.Project(camera_from_world * Eigen::Vector3d(15, 0, 0.6));
  int mismatches = 0, inside = 0;
  for (int v = 0; v < out.labels.rows; ++v)
    for (int u = 0; u < out.labels.cols; ++u) {
      const double pu = u + 0.5, pv = v + 0.5;  // Pixel centre.
      const bool expect_car = pu > a.x() && pu < b.x() && pv > a.y() && pv < b.y();
      const bool is_car = out.labels.at<uint8_t>(v, u) == kCar;
      inside += expect_car;
      mismatches += expect_car != is_car;
      if (is_car) EXPECT_NEAR(out.depth.at<float>(v, u), 15.0, 15e-3);
    }
  EXPECT_GT(inside, 100);
  EXPECT_EQ(mismatches, 0);
}

Scene StreetScene() {
  Scene scene;
  scene.seed = 11;
  scene.objects.push_back(Ground(1, kRoad, 100, "asphalt"));
  SceneObject walk = Ground(2, kSidewalk, 1, "concrete");
  walk.polygon = {{0, 4}, {60, 4}, {60, 7}, {0, 7}};
  walk.world_from_object.translation.z() = 0.15;
  scene.objects.push_back(walk);
  SceneObject mark = Ground(3, kLaneMarking, 1, "paint");
  mark.polygon = {{2, -0.1}, {40, -0.1}, {40, 0.1}, {2, 0.1}};
  mark.world_from_object.translation.z() = 0.01;
  mark.color = {0.9, 0.9, 0.9};
  scene.objects.push_back(mark);
  SceneObject house = Box(4, kBuilding, {30, 12, 6}, {14, 8, 12}, "plaster");
  house.params["window_rows"] = 3;
  house.params["window_cols"] = 4;
  scene.objects.push_back(house);
  scene.objects.push_back(Box(5, kCar, {18, -3, 0.75}, {4.2, 1.8, 1.5}, "car_paint"));
  SceneObject trunk;
  trunk.instance_id = 6;
  trunk.class_id = kVegetation;
  trunk.shape = Shape::kCylinder;
  trunk.world_from_object.translation = {12, 6, 0};
  trunk.size = {0.2, 0.2, 3};
  trunk.material = "bark";
  scene.objects.push_back(trunk);
  SceneObject canopy = trunk;
  canopy.instance_id = 7;
  canopy.shape = Shape::kEllipsoid;
  canopy.world_from_object.translation = {12, 6, 4};
  canopy.size = {2, 2, 1.8};
  canopy.material = "foliage";
  canopy.color = {0.2, 0.45, 0.15};
  scene.objects.push_back(canopy);
  SceneObject pole = trunk;
  pole.instance_id = 8;
  pole.class_id = kPole;
  pole.world_from_object.translation = {25, -6, 0};
  pole.size = {0.1, 0.1, 5};
  pole.material = "metal";
  scene.objects.push_back(pole);
  return scene;
}

TEST_F(RenderVtkTest, LabelsAreExactClassIds) {
  const Scene scene = StreetScene();
  auto r = CreateRenderer("vtk");
  r->SetScene(scene, Overcast());
  const RenderResult out = r->Render(camera_, LookAlongX({0, 0, 1.6}), 1);
  std::set<int> allowed = {kSky};
  for (const auto& o : scene.objects) allowed.insert(o.class_id);
  std::map<int, int> count;
  for (int v = 0; v < out.labels.rows; ++v)
    for (int u = 0; u < out.labels.cols; ++u) {
      const int l = out.labels.at<uint8_t>(v, u);
      ASSERT_TRUE(allowed.count(l)) << "id " << l << " at " << u << "," << v;
      ++count[l];
      // Sky has no depth and everything else has.
      ASSERT_EQ(l == kSky, out.depth.at<float>(v, u) == 0.0f) << u << "," << v;
    }
  for (int id : allowed) EXPECT_GT(count[id], 0) << "class " << id << " not visible";
}

TEST_F(RenderVtkTest, RendersAreDeterministic) {
  const Scene scene = StreetScene();
  Appearance a = Appearance::FromParams({{"sensor_noise_sigma", 0.02}, {"overcast", 0.0}});
  RenderResult first, second;
  {
    auto r = CreateRenderer("vtk");
    r->SetScene(scene, a);
    first = r->Render(camera_, LookAlongX({0, 0, 1.6}), 5);
  }
  {
    auto r = CreateRenderer("vtk");
    r->SetScene(scene, a);
    r->Render(camera_, LookAlongX({3, 0, 1.6}), 5);  // A different view first.
    second = r->Render(camera_, LookAlongX({0, 0, 1.6}), 5);
  }
  EXPECT_EQ(cv::norm(first.rgb, second.rgb, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(first.depth, second.depth, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(first.labels, second.labels, cv::NORM_INF), 0);
}

}  // namespace
}  // namespace janus::sim
