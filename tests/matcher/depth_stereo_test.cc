// Stereo depth (SGBM, 3-way) on a street rendered by the real VTK renderer through
// `janus generate`: front/front_right and rear/rear_right pairs at 320x240.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/dataset.h"
#include "core/error.h"
#include "matcher/depth/depth_source.h"
#include "matcher/depth/stereo_depth.h"
#include "tests/sim/render_test_util.h"
#include "tests/test_util.h"

namespace janus {
namespace {

namespace fs = std::filesystem;
using testing_util::RunJanus;
using testing_util::TempDir;

// tiny.yaml's street at twice the resolution, one traverse, a frame every 10 m.
constexpr const char* kWorld = R"(seed: 7
route:
  length_m: 100
  end_margin_m: 40
  min_straight_m: 60
  max_straight_m: 90
  curve_probability: 1.0
  min_curve_radius_m: 40
  max_curve_radius_m: 60
  min_curve_angle_deg: 20
  max_curve_angle_deg: 30
  intersection_spacing_m: 70
density:
  building_frontage: 0.8
rig:
  width: 320
  height: 240
  hfov_deg: 65
  camera_height_m: 1.6
  stereo_baseline_m: 0.54
  cameras: [front, rear, front_right, rear_right]
traverses:
  - name: day
    direction: forward
    condition: overcast_summer
    frame_spacing_m: 10
)";

class StereoDepthTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    testing_util::EnsureDisplay();
    tmp_ = new TempDir();
    const fs::path world = tmp_->path() / "stereo_world.yaml";
    std::ofstream(world) << kWorld;
    const auto r = RunJanus("-q generate " + world.string() + " -o " + Root().string());
    generate_exit_ = r.exit_code;
    generate_err_ = r.err;
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }
  static fs::path Root() { return tmp_->path() / "ds"; }
  void SetUp() override { ASSERT_EQ(generate_exit_, 0) << generate_err_; }

  static TempDir* tmp_;
  static int generate_exit_;
  static std::string generate_err_;
};
TempDir* StereoDepthTest::tmp_ = nullptr;
int StereoDepthTest::generate_exit_ = -1;
std::string StereoDepthTest::generate_err_;

TEST_F(StereoDepthTest, MedianRelativeErrorUnderThreePercentOnValidPixels) {
  const Dataset ds = Dataset::Open(Root());
  DepthSourceOptions o;
  o.type = "stereo";
  const auto source = DepthSource::Create(o);
  for (const std::string camera : {"front", "rear"}) {
    source->Validate(ds, "day", camera);
    const StereoRig rig = ResolveStereoRig(ds, "day", camera, o.stereo);
    EXPECT_EQ(rig.right_camera, camera + "_right");
    EXPECT_NEAR(rig.baseline_m, 0.54, 1e-9);
    EXPECT_FALSE(rig.mirrored);
    std::vector<double> rel;
    long gt_pixels = 0;
    const int n = ds.ReadTraverse("day").num_frames;
    ASSERT_GE(n, 4);
    for (int f = 0; f < n; ++f) {
      const cv::Mat gt = ds.ReadDepth("day", camera, f);
      const cv::Mat z = source->Depth(ds, "day", camera, f);
      ASSERT_EQ(z.size(), gt.size());
      for (int i = 0; i < gt.rows * gt.cols; ++i) {
        const float g = gt.at<float>(i), p = z.at<float>(i);
        if (g <= 0) continue;
        ++gt_pixels;
        if (p > 0) rel.push_back(std::abs(p - g) / g);
      }
    }
    std::nth_element(rel.begin(), rel.begin() + rel.size() / 2, rel.end());
    const double median = rel[rel.size() / 2];
    const double coverage = static_cast<double>(rel.size()) / gt_pixels;
    std::printf("stereo %s: median relative error %.4f over %zu valid pixels (coverage %.3f)\n",
                camera.c_str(), median, rel.size(), coverage);
    EXPECT_LT(median, 0.03) << camera;
    EXPECT_GT(coverage, 0.5) << camera;  // SGBM gives depth on most of a textured street.
  }
}

TEST_F(StereoDepthTest, MirroredPairIsTheMirrorImageOfTheDepth) {
  // The same pair seen in a mirror has its partner on the left: ResolveStereoRig flags it
  // and StereoDepth must give exactly the mirrored depth.
  const Dataset ds = Dataset::Open(Root());
  StereoDepthOptions o;
  StereoRig rig = ResolveStereoRig(ds, "day", "front", o);
  const cv::Mat left = ds.ReadRgb("day", "front", 1), right = ds.ReadRgb("day", "front_right", 1);
  const cv::Mat z = StereoDepth(left, right, rig, o);
  cv::Mat ml, mr, mz;
  cv::flip(left, ml, 1);
  cv::flip(right, mr, 1);
  rig.mirrored = true;
  cv::flip(StereoDepth(ml, mr, rig, o), mz, 1);
  EXPECT_EQ(cv::norm(z, mz, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(z), z.total() / 2);
}

TEST_F(StereoDepthTest, SameDepthWhateverOpenCvsThreadCount) {
  const Dataset ds = Dataset::Open(Root());
  StereoDepthOptions o;
  const StereoRig rig = ResolveStereoRig(ds, "day", "rear", o);
  const cv::Mat left = ds.ReadRgb("day", "rear", 2), right = ds.ReadRgb("day", "rear_right", 2);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const cv::Mat one = StereoDepth(left, right, rig, o);
  cv::setNumThreads(4);
  const cv::Mat four = StereoDepth(left, right, rig, o);
  cv::setNumThreads(threads);
  EXPECT_EQ(cv::norm(one, four, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace janus
