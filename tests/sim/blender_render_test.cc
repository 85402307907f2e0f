// The Blender backend against the VTK backend on the same scenes: depth within 1 % on
// >= 99 % of the pixels where both see geometry, labels equal on >= 98 % of the pixels,
// the same poses and calib; the CLI path (--renderer blender --samples N) and its errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/dataset.h"
#include "core/io.h"
#include "sim/render/backends.h"
#include "sim/render/blender/blender_renderer.h"
#include "sim/render/renderer.h"
#include "sim/scene.h"
#include "tests/sim/render_test_util.h"
#include "tests/test_util.h"

namespace janus {
namespace {

namespace fs = std::filesystem;
using testing_util::RunJanus;
using testing_util::TempDir;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Agreement of two renders of one view.
struct Agreement {
  double depth_fraction = 0;   // Share of both-hit pixels whose depths agree within 1 %.
  double label_fraction = 0;   // Share of all pixels with the same label.
  double both_hit_fraction = 0;  // Share of pixels where both see geometry.
};

Agreement Compare(const cv::Mat& depth_a, const cv::Mat& labels_a, const cv::Mat& depth_b,
                  const cv::Mat& labels_b) {
  EXPECT_EQ(depth_a.size(), depth_b.size());
  EXPECT_EQ(labels_a.size(), labels_b.size());
  long both = 0, close = 0, same = 0;
  const long n = static_cast<long>(depth_a.total());
  for (int y = 0; y < depth_a.rows; ++y) {
    for (int x = 0; x < depth_a.cols; ++x) {
      const float a = depth_a.at<float>(y, x), b = depth_b.at<float>(y, x);
      if (a > 0 && b > 0) {
        ++both;
        if (std::abs(a - b) <= 0.01 * a) ++close;
      }
      if (labels_a.at<unsigned char>(y, x) == labels_b.at<unsigned char>(y, x)) ++same;
    }
  }
  Agreement r;
  r.depth_fraction = both ? static_cast<double>(close) / both : 0.0;
  r.label_fraction = static_cast<double>(same) / n;
  r.both_hit_fraction = static_cast<double>(both) / n;
  return r;
}

// A 100 m street at 64x48: a summer traverse forward and an autumn night traverse
// backward (bare trees, sparse foliage and lit windows come from seeded draws that the
// Blender script must reproduce), front and rear cameras, 11 frames each.
std::string WorldYaml() {
  return "seed: 5\n"
         "route:\n  length_m: 100\n  end_margin_m: 30\n  intersection_spacing_m: 40\n"
         "rig:\n  width: 64\n  height: 48\n  cameras: [front, rear]\n"
         "traverses:\n"
         "  - name: fwd\n    direction: forward\n    condition: overcast_summer\n    frame_spacing_m: 10\n"
         "  - name: bwd\n    direction: backward\n    condition: night_autumn\n    frame_spacing_m: 10\n";
}

class BlenderRenderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    testing_util::EnsureDisplay();
    dir_ = new TempDir();
    const fs::path yaml = dir_->path() / "world.yaml";
    std::ofstream(yaml) << WorldYaml();
    const auto vtk = RunJanus("-q generate " + yaml.string() + " -o " + (dir_->path() / "vtk").string());
    ASSERT_EQ(vtk.exit_code, 0) << vtk.err;
    const auto blender = RunJanus("-q generate " + yaml.string() + " -o " + (dir_->path() / "blender").string() +
                                  " --renderer blender");
    ASSERT_EQ(blender.exit_code, 0) << blender.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path Vtk() { return dir_->path() / "vtk"; }
  static fs::path Blender() { return dir_->path() / "blender"; }
  static TempDir* dir_;
};
TempDir* BlenderRenderTest::dir_ = nullptr;

TEST_F(BlenderRenderTest, SamePosesCalibAndScene) {
  EXPECT_EQ(Slurp(Vtk() / "world" / "scene.json"), Slurp(Blender() / "world" / "scene.json"));
  for (const std::string t : {"fwd", "bwd"}) {
    EXPECT_EQ(Slurp(Vtk() / t / "poses.csv"), Slurp(Blender() / t / "poses.csv")) << t;
    EXPECT_EQ(Slurp(Vtk() / t / "traverse.yaml"), Slurp(Blender() / t / "traverse.yaml")) << t;
    for (const std::string c : {"front", "rear"}) {
      const std::string calib = Slurp(Vtk() / t / c / "calib.yaml");
      EXPECT_FALSE(calib.empty());
      EXPECT_EQ(calib, Slurp(Blender() / t / c / "calib.yaml")) << t << "/" << c;
    }
  }
}

TEST_F(BlenderRenderTest, DepthAndLabelsAgreeWithVtk) {
  const Dataset vtk = Dataset::Open(Vtk());
  const Dataset blender = Dataset::Open(Blender());
  int frames = 0;
  double worst_depth = 1, worst_labels = 1;
  for (const std::string t : {"fwd", "bwd"}) {
    const auto poses = vtk.ReadPoses(t);
    ASSERT_GE(poses.size(), 3u);
    for (const std::string c : {"front", "rear"}) {
      for (const FramePose& p : poses) {
        const std::string name = t + "/" + c + "/" + FrameName(p.frame);
        const cv::Mat dv = ReadDepthExr(Vtk() / t / c / "depth" / (FrameName(p.frame) + ".exr"));
        const cv::Mat db = ReadDepthExr(Blender() / t / c / "depth" / (FrameName(p.frame) + ".exr"));
        const cv::Mat lv = ReadImage(Vtk() / t / c / "labels" / (FrameName(p.frame) + ".png"), cv::IMREAD_UNCHANGED);
        const cv::Mat lb = ReadImage(Blender() / t / c / "labels" / (FrameName(p.frame) + ".png"), cv::IMREAD_UNCHANGED);
        const cv::Mat rgb = ReadImage(Blender() / t / c / "rgb" / (FrameName(p.frame) + ".png"), cv::IMREAD_COLOR);
        ASSERT_EQ(rgb.size(), cv::Size(64, 48)) << name;
        ASSERT_EQ(db.size(), cv::Size(64, 48)) << name;
        const Agreement a = Compare(dv, lv, db, lb);
        // The street fills most of the view: the comparison is over many pixels.
        EXPECT_GT(a.both_hit_fraction, 0.4) << name;
        EXPECT_GE(a.depth_fraction, 0.99) << name;
        EXPECT_GE(a.label_fraction, 0.98) << name;
        worst_depth = std::min(worst_depth, a.depth_fraction);
        worst_labels = std::min(worst_labels, a.label_fraction);
        // A real image: not flat.
        cv::Scalar mean, stddev;
        cv::meanStdDev(rgb, mean, stddev);
        EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 15.0) << name;
        ++frames;
      }
    }
  }
  EXPECT_GE(frames, 12);
  std::printf("blender vs vtk over %d frames: worst frame depth within 1 %% on %.4f of both-hit pixels, "
              "labels equal on %.4f of pixels\n", frames, worst_depth, worst_labels);
}

// The night traverse is darker than the summer one in Blender too (median brightness),
// with lit windows and lamps (bright pixels).
int MedianGray(const cv::Mat& bgr) {
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  std::vector<unsigned char> v(gray.begin<unsigned char>(), gray.end<unsigned char>());
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

TEST_F(BlenderRenderTest, NightIsDarkWithLights) {
  const cv::Mat day = ReadImage(Blender() / "fwd" / "front" / "rgb" / "000001.png", cv::IMREAD_COLOR);
  const cv::Mat night = ReadImage(Blender() / "bwd" / "front" / "rgb" / "000001.png", cv::IMREAD_COLOR);
  EXPECT_LT(MedianGray(night), 0.5 * MedianGray(day));
  cv::Mat gray;
  cv::cvtColor(night, gray, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(gray > 200), 10);
}

// A hand-built scene with an off-centre principal point and fx != fy: Blender's camera
// (sensor fit, shift, pixel aspect) matches VTK's projection from K.
TEST(BlenderRendererTest, IntrinsicsMatchVtk) {
  testing_util::EnsureDisplay();
  sim::Scene scene;
  scene.seed = 1;
  auto add_box = [&](int id, int cls, const Eigen::Vector3d& centre, const Eigen::Vector3d& size) {
    sim::SceneObject o;
    o.instance_id = id;
    o.class_id = cls;
    o.type = "box";
    o.shape = sim::Shape::kBox;
    o.world_from_object.translation = centre;
    o.size = size;
    o.material = "concrete";
    scene.objects.push_back(o);
  };
  add_box(1, kBuilding, {20, 0, 5}, {1, 40, 10});   // A wall 20 m ahead.
  add_box(2, 8, {10, 1.5, 1}, {2, 1, 2});           // A car-sized box, left.
  add_box(3, 7, {8, -2, 2}, {0.3, 0.3, 4});         // A pole, right.
  sim::SceneObject ground;
  ground.instance_id = 4;
  ground.class_id = 3;
  ground.type = "road";
  ground.shape = sim::Shape::kPolygon;
  ground.polygon = {{-5, -20}, {30, -20}, {30, 20}, {-5, 20}};
  ground.material = "asphalt";
  scene.objects.push_back(ground);

  Camera cam;
  cam.width = 64;
  cam.height = 48;
  cam.K << 50, 0, 27, 0, 40, 21, 0, 0, 1;
  const Pose world_from_camera = testing_util::LookAlongX({0, 0, 1.5});
  sim::RenderOptions options;
  options.samples = 2;
  const sim::Appearance appearance;
  sim::RegisterBuiltinRenderers();
  auto vtk = sim::CreateRenderer("vtk", options);
  vtk->SetScene(scene, appearance);
  const sim::RenderResult rv = vtk->Render(cam, world_from_camera, 1);
  auto blender = sim::CreateRenderer("blender", options);
  blender->SetScene(scene, appearance);
  const sim::RenderResult rb = blender->Render(cam, world_from_camera, 1);
  ASSERT_EQ(rb.depth.size(), cv::Size(64, 48));
  const Agreement a = Compare(rv.depth, rv.labels, rb.depth, rb.labels);
  EXPECT_GT(a.both_hit_fraction, 0.5);
  EXPECT_GE(a.depth_fraction, 0.99);
  EXPECT_GE(a.label_fraction, 0.98);
  // The wall's planar depth is exactly 19.5 m (its face at x = 19.5) where it is seen.
  int wall = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      if (rb.labels.at<unsigned char>(y, x) == kBuilding) {
        EXPECT_NEAR(rb.depth.at<float>(y, x), 19.5, 19.5 * 1e-4);
        ++wall;
      }
  EXPECT_GT(wall, 100);
  // Above the wall is sky: depth 0, label sky.
  EXPECT_EQ(rb.labels.at<unsigned char>(0, 32), kSky);
  EXPECT_EQ(rb.depth.at<float>(0, 32), 0.0f);
  // Deterministic: the same job renders the same pixels.
  const sim::RenderResult again = blender->Render(cam, world_from_camera, 1);
  EXPECT_EQ(cv::norm(rb.rgb, again.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(rb.depth, again.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(rb.labels, again.labels, cv::NORM_INF), 0.0);
}

// janus render --renderer blender re-renders a frame range with --samples; --samples 0 is
// bad input; Blender missing or failing gives one clear error and writes no frame.
class BlenderCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path yaml = dir_.path() / "world.yaml";
    std::ofstream(yaml) << WorldYaml();
    const auto r = RunJanus("-q generate " + yaml.string() + " -o " + Data().string() + " --no-render");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  void TearDown() override {
    unsetenv("JANUS_BLENDER");
    unsetenv("JANUS_BLENDER_SCRIPT");
  }
  fs::path Data() const { return dir_.path() / "data"; }
  int CountFrames() const {
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(Data()))
      if (e.is_regular_file() && (e.path().extension() == ".png" || e.path().extension() == ".exr")) ++n;
    return n;
  }
  TempDir dir_;
};

TEST_F(BlenderCliTest, RendersAFrameRange) {
  const auto r = RunJanus("render " + Data().string() + " --renderer blender --samples 2 --traverse fwd"
                          " --camera front --frames 1:3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out + r.err, ::testing::HasSubstr("render: 2 frames written"));
  for (int f : {1, 2}) {
    EXPECT_TRUE(fs::exists(Data() / "fwd" / "front" / "rgb" / (FrameName(f) + ".png")));
    EXPECT_TRUE(fs::exists(Data() / "fwd" / "front" / "depth" / (FrameName(f) + ".exr")));
    EXPECT_TRUE(fs::exists(Data() / "fwd" / "front" / "labels" / (FrameName(f) + ".png")));
  }
  EXPECT_EQ(CountFrames(), 6);
}

TEST_F(BlenderCliTest, BadSamplesIsInputError) {
  const auto r = RunJanus("render " + Data().string() + " --renderer blender --samples 0");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("samples"));
  EXPECT_EQ(CountFrames(), 0);
}

TEST_F(BlenderCliTest, MissingBlenderSaysWhatToInstall) {
  setenv("JANUS_BLENDER", (dir_.path() / "no_such_blender").c_str(), 1);
  const auto r = RunJanus("render " + Data().string() + " --renderer blender --traverse fwd --frames 0:1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("not found"));
  EXPECT_THAT(r.err, ::testing::HasSubstr("blender package"));
  EXPECT_EQ(CountFrames(), 0);
}

TEST_F(BlenderCliTest, FailingBlenderQuotesItsStderr) {
  setenv("JANUS_BLENDER", "/bin/false", 1);
  auto r = RunJanus("render " + Data().string() + " --renderer blender --traverse fwd --frames 0:1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("exited with code 1"));
  EXPECT_EQ(CountFrames(), 0);
  // A script that fails half-way: its Python traceback is in the message, and the frames
  // it did not finish are not written.
  unsetenv("JANUS_BLENDER");
  const fs::path script = dir_.path() / "failing.py";
  std::ofstream(script) << "import sys\nprint('JANUS_FRAME_DONE_NOT', flush=True)\n"
                           "raise RuntimeError('janus test: scene build failed')\n";
  setenv("JANUS_BLENDER_SCRIPT", script.c_str(), 1);
  r = RunJanus("render " + Data().string() + " --renderer blender --traverse fwd --camera front --frames 0:2");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, ::testing::HasSubstr("janus test: scene build failed"));
  EXPECT_THAT(r.err, ::testing::HasSubstr("after 0 of 2 frames"));
  EXPECT_EQ(CountFrames(), 0);
}

}  // namespace
}  // namespace janus
