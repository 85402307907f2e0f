#include "matcher/depth/keypoint_depth_source.h"

#include <gtest/gtest.h>

#include "core/dataset.h"
#include "core/error.h"
#include "core/rng.h"
#include "tests/test_util.h"

namespace janus {
namespace {

using testing_util::TempDir;

constexpr int kW = 64, kH = 48, kFrames = 3, kRows = 3, kCols = 4, kC = 8;

cv::Mat GtDepth(int frame) {
  cv::Mat d(kH, kW, CV_32FC1);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) d.at<float>(r, c) = static_cast<float>(3.0 + 0.5 * c + r + frame);
  return d;
}

TEST(KeypointDepthSource, GtAndNoisyDepthsAtTheKeypoints) {
  TempDir tmp;
  testing_util::WriteDatasetHeader(tmp.path(), "t0", kFrames);
  DatasetWriter w(tmp.path());
  MountedCamera cam;
  cam.name = "front";
  cam.camera = Camera::FromHorizontalFov(kW, kH, 65);
  w.WriteCalib("t0", cam);
  for (int f = 0; f < kFrames; ++f) w.WriteDepth("t0", "front", f, GtDepth(f));
  const Dataset ds = Dataset::Open(tmp.path());

  Rng rng(3);
  std::vector<DenseTensor> tensors;
  MatchTraverse mt;
  mt.name = "t0/front";
  for (int f = 0; f < kFrames; ++f) {
    DenseTensor x(kRows, kCols, kC);
    for (float& v : x.data) v = static_cast<float>(rng.Uniform());
    tensors.push_back(x);
  }
  for (const auto& x : tensors) mt.tensors.push_back(x.View());
  ComputeAllKeypoints(&mt, 1);

  DepthSourceOptions gt;
  EXPECT_THROW(SetKeypointDepths(*DepthSource::Create(gt), {}, 1, &mt), InputError);  // No dataset.
  mt.dataset = &ds;
  mt.traverse = "t0";
  mt.camera = "front";
  SetKeypointDepths(*DepthSource::Create(gt), {}, 1, &mt);
  ASSERT_EQ(mt.keypoint_depth_m.size(), static_cast<size_t>(kFrames));
  for (int f = 0; f < kFrames; ++f) {
    const auto expected = KeypointDepths(mt.keypoints[f], GtDepth(f), {}, "gt");
    EXPECT_EQ(mt.keypoint_depth_m[f], expected) << f;
    // Keypoint k at cell (r, c) samples pixel (floor(c * W / cols), floor(r * H / rows)).
    const int r = mt.keypoints[f].Row(0), c = mt.keypoints[f].Col(0);
    EXPECT_FLOAT_EQ(mt.keypoint_depth_m[f][0], GtDepth(f).at<float>(r * kH / kRows, c * kW / kCols));
  }
  const auto gt_depths = mt.keypoint_depth_m;

  DepthSourceOptions noisy;
  noisy.type = "noisy";
  noisy.noisy.models = {{"multiplicative_gaussian", 0.2}};
  SetKeypointDepths(*DepthSource::Create(noisy), {}, 1, &mt);
  const auto one_thread = mt.keypoint_depth_m;
  SetKeypointDepths(*DepthSource::Create(noisy), {}, 2, &mt);
  EXPECT_EQ(mt.keypoint_depth_m, one_thread);  // Thread-count independent.
  EXPECT_NE(mt.keypoint_depth_m, gt_depths);

  DepthSourceOptions stereo;
  stereo.type = "stereo";
  EXPECT_THROW(SetKeypointDepths(*DepthSource::Create(stereo), {}, 1, &mt), InputError);
}

}  // namespace
}  // namespace janus
