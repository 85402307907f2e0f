// Appearance conditions in the VTK renderer: every preset renders and changes the image;
// interpolating between presets changes it monotonically.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "core/dataset.h"
#include "core/error.h"
#include "sim/condition.h"
#include "sim/render/backends.h"
#include "sim/render/renderer.h"
#include "sim/traverse.h"
#include "sim/world.h"
#include "tests/sim/render_test_util.h"

namespace janus::sim {
namespace {

class RenderConditionsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    testing_util::EnsureDisplay();
    WorldOptions w;
    w.seed = 5;
    w.route.length_m = 100;
    w.route.end_margin_m = 40;
    scene_ = new Scene(GenerateWorld(w));
    TraverseOptions t;
    t.frame_spacing_m = 10;
    RigOptions rig;
    rig.width = 160;
    rig.height = 120;
    rig.cameras = {"front", "rear"};
    plan_ = new TraversePlan(PlanTraverse(*scene_, t, rig));
    RegisterBuiltinRenderers();
    renderer_ = CreateRenderer("vtk").release();
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete plan_;
    delete scene_;
  }

  // The front camera's image of the middle frame under `params`.
  static RenderResult RenderWith(const ConditionParams& params) {
    renderer_->SetScene(*scene_, Appearance::FromParams(params), plan_->present_groups);
    const FramePose& pose = plan_->poses[plan_->poses.size() / 2];
    const MountedCamera& cam = plan_->cameras[0];
    return renderer_->Render(cam.camera, WorldFromCamera(pose.world_from_vehicle, cam.camera_from_vehicle),
                             17, &pose.world_from_vehicle);
  }

  static Scene* scene_;
  static TraversePlan* plan_;
  static Renderer* renderer_;
};
Scene* RenderConditionsTest::scene_ = nullptr;
TraversePlan* RenderConditionsTest::plan_ = nullptr;
Renderer* RenderConditionsTest::renderer_ = nullptr;

// Mean absolute difference of two BGR images, grey levels per channel.
double MeanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3.0;
}

TEST_F(RenderConditionsTest, EveryPresetRendersAndDiffersFromOvercastSummer) {
  const RenderResult base = RenderWith(ConditionPreset("overcast_summer").ToMap());
  for (const std::string& name : ConditionPresetNames()) {
    if (name == "overcast_summer") continue;
    const RenderResult r = RenderWith(ConditionPreset(name).ToMap());
    // Geometry (depth, labels) is the condition-independent part, except bare trees.
    EXPECT_GT(MeanAbsDiff(r.rgb, base.rgb), 4.0) << name;
    // Depth is exact in every condition wherever the class map says something is there.
    for (int v = 0; v < r.depth.rows; ++v)
      for (int u = 0; u < r.depth.cols; ++u)
        ASSERT_EQ(r.depth.at<float>(v, u) == 0.0f, r.labels.at<uint8_t>(v, u) == kSky) << name;
  }
}

// Every parameter of the one appearance model (ConditionParameters()) reaches the VTK image:
// moving any one of them alone (angles by 40 degrees, every other parameter by half its
// range or by 0.5, whichever is less) changes the front view by day (sunny_noon), at night
// (night_autumn, where the lamps, lit windows and headlights show) or in fog (fog, where the
// fog's colour shows). The renders are deterministic, so a parameter no renderer code reads
// changes nothing at all. The smallest change measured: 0.004 grey levels (the grass colour:
// little grass in view); the check is that it exceeds 0.001.
TEST_F(RenderConditionsTest, EveryConditionParameterChangesTheImage) {
  std::map<std::string, RenderResult> base;
  for (const char* preset : {"sunny_noon", "night_autumn", "fog"}) base[preset] = RenderWith(ConditionPreset(preset).ToMap());
  for (const ConditionParameter& p : ConditionParameters()) {
    const std::string name = p.name;
    const bool angle = name.size() > 4 && name.substr(name.size() - 4) == "_deg";
    const double delta = angle ? 40.0 : std::min(0.5 * (p.max - p.min), 0.5);
    double largest = 0;
    for (const auto& [preset, image] : base) {
      ConditionParams params = ConditionPreset(preset).ToMap();
      double& v = params.at(name);
      v = v + delta <= p.max ? v + delta : v - delta;
      largest = std::max(largest, MeanAbsDiff(RenderWith(params).rgb, image.rgb));
    }
    std::printf("%-22s %.3f\n", p.name, largest);
    EXPECT_GT(largest, 0.001) << name << " changes no image: does the VTK renderer read it?";
  }
}

TEST_F(RenderConditionsTest, NightIsDarkerAndFogIsFlatter) {
  auto mean_grey = [](const cv::Mat& bgr) {
    const cv::Scalar m = cv::mean(bgr);
    return (m[0] + m[1] + m[2]) / 3.0;
  };
  // Contrast of the far part of the image (sky and anything beyond 30 m).
  auto contrast = [](const RenderResult& r) {
    const cv::Mat far = (r.depth == 0.0f) | (r.depth > 30.0f);
    cv::Scalar mean, sd;
    cv::meanStdDev(r.rgb, mean, sd, far);
    return (sd[0] + sd[1] + sd[2]) / 3.0;
  };
  const RenderResult day = RenderWith(ConditionPreset("overcast_summer").ToMap());
  const RenderResult night = RenderWith(ConditionPreset("night_autumn").ToMap());
  const RenderResult fog = RenderWith(ConditionPreset("fog").ToMap());
  EXPECT_LT(mean_grey(night.rgb), 0.7 * mean_grey(day.rgb));
  EXPECT_LT(contrast(fog), 0.6 * contrast(day));
}

TEST_F(RenderConditionsTest, ImageChangeGrowsMonotonicallyWithAlpha) {
  for (const char* to : {"night_autumn", "fog", "snow", "sunset"}) {
    auto at = [&](double alpha) {
      ConditionParams p = Interpolate(ConditionPreset("overcast_summer"), ConditionPreset(to), alpha).ToMap();
      p["sensor_noise_sigma"] = 0;  // Noise would add a constant floor to every difference.
      return RenderWith(p).rgb;
    };
    const cv::Mat base = at(0.0);
    double previous = 0;
    for (double alpha : {0.25, 0.5, 0.75, 1.0}) {
      const double change = MeanAbsDiff(at(alpha), base);
      EXPECT_GT(change, previous) << to << " alpha " << alpha;
      previous = change;
    }
    EXPECT_GT(previous, 4.0) << to;
  }
}

TEST_F(RenderConditionsTest, OutOfRangeParameterIsInputError) {
  EXPECT_THROW(Appearance::FromParams({{"fog_density", -1.0}}, "t.yaml"), InputError);
  EXPECT_THROW(Appearance::FromParams({{"night", 1.5}}, "t.yaml"), InputError);
  EXPECT_THROW(Appearance::FromParams({{"sky_color_g", std::nan("")}}, "t.yaml"), InputError);
}

}  // namespace
}  // namespace janus::sim
