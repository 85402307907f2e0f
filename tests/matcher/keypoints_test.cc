#include "matcher/keypoints.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"

namespace janus {
namespace {

// 1 x 3 grid, C = 2: channel 0 peaks at cells 0 and 2 (a tie: the first wins), channel 1
// at cell 1.
TEST(Keypoints, ArgmaxFirstMaximumNormsAndDistances) {
  DenseTensor t(1, 3, 2);
  t.At(0, 0, 0) = 3; t.At(0, 0, 1) = 4;   // norm 5
  t.At(0, 1, 0) = 0; t.At(0, 1, 1) = 5;   // norm 5
  t.At(0, 2, 0) = 3; t.At(0, 2, 1) = 0;   // norm 3
  const FrameKeypoints kp = ComputeKeypoints(t.View());
  EXPECT_EQ(kp.cell[0], 0);
  EXPECT_EQ(kp.cell[1], 1);
  EXPECT_FLOAT_EQ(kp.inv_norm[0], 0.2f);
  EXPECT_FLOAT_EQ(kp.inv_norm[2], 1.f / 3);
  float d[2];
  kp.Descriptor(t.View(), 0, d);
  EXPECT_FLOAT_EQ(d[0], 0.6f);
  EXPECT_FLOAT_EQ(d[1], 0.8f);

  // Second frame: channel 0 peaks at cell 2 (3,0)->(1,0); channel 1 at cell 0 (0, 1).
  DenseTensor u(1, 3, 2);
  u.At(0, 0, 0) = 0; u.At(0, 0, 1) = 2;
  u.At(0, 2, 0) = 7; u.At(0, 2, 1) = 0;
  const FrameKeypoints ku = ComputeKeypoints(u.View());
  EXPECT_EQ(ku.cell[0], 2);
  EXPECT_EQ(ku.cell[1], 0);
  float out[2];
  KeypointDistances(t.View(), kp, u.View(), ku, out);
  // channel 0: (0.6, 0.8) . (1, 0) = 0.6; channel 1: (0, 1) . (0, 1) = 1.
  EXPECT_NEAR(out[0], 0.4f, 1e-6);
  EXPECT_NEAR(out[1], 0.0f, 1e-6);
}

// keypoint_channels K < C: only the first K channels give keypoints; the channels after them
// extend every keypoint's descriptor (its norm and its cosines). 1 x 3 grid, C = 3, K = 2.
TEST(Keypoints, OnlyTheKeypointChannelsGiveKeypointsAndEveryChannelDescribes) {
  DenseTensor t(1, 3, 3);
  t.keypoint_channels = 2;
  t.At(0, 0, 0) = 3; t.At(0, 0, 1) = 0; t.At(0, 0, 2) = 4;  // norm 5
  t.At(0, 1, 0) = 0; t.At(0, 1, 1) = 2; t.At(0, 1, 2) = 9;  // channel 2 peaks here: no keypoint
  const FrameKeypoints kp = ComputeKeypoints(t.View());
  ASSERT_EQ(kp.channels, 2);
  EXPECT_EQ(kp.dims, 3);
  ASSERT_EQ(kp.cell.size(), 2u);
  ASSERT_EQ(kp.order.size(), 2u);
  EXPECT_EQ(kp.cell[0], 0);
  EXPECT_EQ(kp.cell[1], 1);
  EXPECT_FLOAT_EQ(kp.inv_norm[0], 0.2f);  // Over all three channels.
  float d[3];
  kp.Descriptor(t.View(), 0, d);
  EXPECT_FLOAT_EQ(d[0], 0.6f);
  EXPECT_FLOAT_EQ(d[1], 0.f);
  EXPECT_FLOAT_EQ(d[2], 0.8f);
  DenseTensor u(1, 3, 3);
  u.keypoint_channels = 2;
  u.At(0, 2, 0) = 1; u.At(0, 2, 1) = 0; u.At(0, 2, 2) = 1;  // channel 0's keypoint: (1, 0, 1) / sqrt 2
  u.At(0, 0, 1) = 1;                                           // channel 1's keypoint: (0, 1, 0)
  const FrameKeypoints ku = ComputeKeypoints(u.View());
  float out[2];
  KeypointDistances(t.View(), kp, u.View(), ku, out);
  // channel 0: (0.6, 0, 0.8) . (1, 0, 1) / sqrt 2 = 1.4 / sqrt 2; channel 1: (0, 2, 9) / sqrt 85 . (0, 1, 0).
  EXPECT_NEAR(out[0], 1 - 1.4 / std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(out[1], 1 - 2 / std::sqrt(85.0), 1e-6);
  // Two tensors whose keypoint channels differ cannot be matched.
  DenseTensor all(1, 3, 3);
  EXPECT_THROW(CheckSameShape(t.View(), all.View(), "frame"), InputError);
}

TEST(Keypoints, ZeroVectorHasDistanceOne) {
  DenseTensor a(1, 1, 3), b(1, 1, 3);
  b.At(0, 0, 1) = 1;
  const auto ka = ComputeKeypoints(a.View()), kb = ComputeKeypoints(b.View());
  float out[3];
  KeypointDistances(a.View(), ka, b.View(), kb, out);
  for (float v : out) EXPECT_FLOAT_EQ(v, 1.f);
}

TEST(Keypoints, LongVectorsMatchDoublePrecision) {
  const int C = 2048 + 5;
  DenseTensor a(2, 2, C), b(2, 2, C);
  for (int i = 0; i < static_cast<int>(a.data.size()); ++i) {
    a.data[i] = std::sin(0.37 * i) + 1.1;
    b.data[i] = std::cos(0.11 * i) + 1.2;
  }
  const auto ka = ComputeKeypoints(a.View()), kb = ComputeKeypoints(b.View());
  std::vector<float> out(C);
  KeypointDistances(a.View(), ka, b.View(), kb, out.data());
  for (int k = 0; k < C; k += 97) {
    const float* x = a.View().Cell(ka.cell[k]);
    const float* y = b.View().Cell(kb.cell[k]);
    double dot = 0, nx = 0, ny = 0;
    for (int i = 0; i < C; ++i) dot += double(x[i]) * y[i], nx += double(x[i]) * x[i], ny += double(y[i]) * y[i];
    EXPECT_NEAR(out[k], 1 - dot / std::sqrt(nx * ny), 1e-5);
  }
}

TEST(Keypoints, DepthPixelFloorAndCentre) {
  KeypointDepthOptions floor_opt, centre_opt;
  centre_opt.sample_cell_centre = true;
  // rows = 2, cols = 3 on a 7 x 5 (W x H) map.
  EXPECT_EQ(KeypointPixel(1, 2, 2, 3, 7, 5, floor_opt), cv::Point(4, 2));   // floor(2*7/3), floor(1*5/2)
  EXPECT_EQ(KeypointPixel(1, 2, 2, 3, 7, 5, centre_opt), cv::Point(5, 3));  // floor(2.5*7/3), floor(1.5*5/2)
  EXPECT_EQ(KeypointPixel(0, 0, 2, 3, 7, 5, floor_opt), cv::Point(0, 0));
}

TEST(Keypoints, DepthsReadAndBadMapsRejected) {
  DenseTensor t(2, 2, 2);
  t.At(1, 1, 0) = 1;  // channel 0 -> cell (1,1)
  t.At(0, 1, 1) = 1;  // channel 1 -> cell (0,1)
  const auto kp = ComputeKeypoints(t.View());
  cv::Mat depth(4, 6, CV_32FC1);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x) depth.at<float>(y, x) = 10 * y + x;
  const auto d = KeypointDepths(kp, depth, {}, "fixture");
  EXPECT_FLOAT_EQ(d[0], 10 * 2 + 3);  // (floor(1*4/2), floor(1*6/2)) = (2, 3)
  EXPECT_FLOAT_EQ(d[1], 0 + 3);
  EXPECT_THROW(KeypointDepths(kp, depth, {}, "fixture", cv::Size(640, 480)), InputError);
  EXPECT_THROW(KeypointDepths(kp, cv::Mat(1, 1, CV_32FC1, cv::Scalar(1)), {}, "fixture"), InputError);
  cv::Mat bad = depth.clone();
  bad.at<float>(2, 3) = std::nanf("");
  EXPECT_THROW(KeypointDepths(kp, bad, {}, "fixture"), InputError);
  EXPECT_THROW(KeypointDepths(kp, cv::Mat(4, 6, CV_8UC1), {}, "fixture"), InputError);
}

}  // namespace
}  // namespace janus
