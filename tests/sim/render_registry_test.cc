// The renderer registry (sim/render/renderer.h): the built-in backends by name, the error
// for an unknown name, a backend registered by the test, and a name registered twice.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <string>

#include "core/error.h"
#include "sim/render/backends.h"
#include "sim/render/renderer.h"

namespace janus::sim {
namespace {

using ::testing::HasSubstr;

// A backend that needs no graphics: every pixel is one colour, depth is far_clip_m
// everywhere, labels are the class id 3.
class ConstantRenderer : public Renderer {
 public:
  explicit ConstantRenderer(const RenderOptions& options) : options_(options) { options_.Check(); }
  void SetScene(const Scene& scene, const Appearance& condition, const GroupPresence& present) override {}
  RenderResult Render(const Camera& camera, const Pose& world_from_camera, uint64_t noise_seed,
                      const Pose* world_from_vehicle) override {
    RenderResult r;
    r.rgb = cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar(7, 8, 9));
    r.depth = cv::Mat(camera.height, camera.width, CV_32FC1, cv::Scalar(options_.far_clip_m));
    r.labels = cv::Mat(camera.height, camera.width, CV_8UC1, cv::Scalar(3));
    return r;
  }

 private:
  RenderOptions options_;
};

std::unique_ptr<Renderer> CreateConstant(const RenderOptions& options) {
  return std::make_unique<ConstantRenderer>(options);
}

// Registers "test_constant" (always available) and "test_unavailable" once per process.
void RegisterTestBackends() {
  static const bool registered = [] {
    RegisterRenderer({"test_constant", CreateConstant, nullptr});
    RegisterRenderer({"test_unavailable", CreateConstant, [] { return std::string("no test device"); }});
    return true;
  }();
  (void)registered;
}

long Count(const std::vector<std::string>& names, const std::string& name) {
  return std::count(names.begin(), names.end(), name);
}

TEST(RenderRegistryTest, BuiltinBackendsAreListedOnce) {
  RegisterBuiltinRenderers();
  RegisterBuiltinRenderers();  // Idempotent.
  const std::vector<std::string> names = RendererBackends();
  EXPECT_EQ(Count(names, "vtk"), 1);
  EXPECT_EQ(Count(names, "blender"), 1);
  // Registration order: vtk first (the default of `janus generate --renderer`).
  ASSERT_GE(names.size(), 2u);
  EXPECT_EQ(names[0], "vtk");
  EXPECT_EQ(names[1], "blender");
}

TEST(RenderRegistryTest, UnknownNameIsInputErrorNamingTheKnownBackends) {
  RegisterBuiltinRenderers();
  try {
    CreateRenderer("nope");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown renderer 'nope' (known: vtk, blender"));
  }
  EXPECT_THROW(RendererUnavailableReason("nope"), InputError);
}

TEST(RenderRegistryTest, RegisteredBackendIsCreatedByName) {
  RegisterTestBackends();
  EXPECT_EQ(Count(RendererBackends(), "test_constant"), 1);
  RenderOptions options;
  options.far_clip_m = 55;
  std::unique_ptr<Renderer> r = CreateRenderer("test_constant", options);
  ASSERT_NE(r, nullptr);
  r->SetScene(Scene{}, Appearance{});
  Camera camera = Camera::FromHorizontalFov(8, 6, 60);
  const RenderResult out = r->Render(camera, Pose(), 1);
  ASSERT_EQ(out.rgb.size(), cv::Size(8, 6));
  EXPECT_EQ(out.rgb.at<cv::Vec3b>(5, 7), cv::Vec3b(7, 8, 9));
  EXPECT_EQ(out.depth.at<float>(0, 0), 55.0f);  // The options reached the backend.
  EXPECT_EQ(out.labels.at<unsigned char>(3, 4), 3);
  // Options are checked by the backend as before.
  options.far_clip_m = 0;
  EXPECT_THROW(CreateRenderer("test_constant", options), OptionViolation);
}

TEST(RenderRegistryTest, UnavailableReasonComesFromTheBackend) {
  RegisterTestBackends();
  EXPECT_EQ(RendererUnavailableReason("test_constant"), "");
  EXPECT_EQ(RendererUnavailableReason("test_unavailable"), "no test device");
  // vtk needs an X server: the reason names DISPLAY when it is unset.
  RegisterBuiltinRenderers();
  const char* d = std::getenv("DISPLAY");
  const std::optional<std::string> saved = d ? std::optional<std::string>(d) : std::nullopt;
  unsetenv("DISPLAY");
  EXPECT_THAT(RendererUnavailableReason("vtk"), HasSubstr("DISPLAY"));
  setenv("DISPLAY", ":99", 1);
  EXPECT_EQ(RendererUnavailableReason("vtk"), "");
  if (saved) setenv("DISPLAY", saved->c_str(), 1); else unsetenv("DISPLAY");
}

// Registering a taken name is a bug (two backends would answer to one name): refused by
// an internal check that aborts.
TEST(RenderRegistryDeathTest, RegisteringANameTwiceAborts) {
  RegisterBuiltinRenderers();
  EXPECT_DEATH(RegisterRenderer({"vtk", CreateConstant, nullptr}), "renderer backend 'vtk' registered twice");
  RegisterTestBackends();
  EXPECT_DEATH(RegisterRenderer({"test_constant", CreateConstant, nullptr}), "registered twice");
}

}  // namespace
}  // namespace janus::sim
