#include "analysis/depth_quality/depth_quality.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rng.h"

namespace janus {
namespace {

TEST(DepthQuality, MetricsOfAHandComputedExample) {
  // gt 10 everywhere; predictions 10, 12, 8, 20 and one missing.
  cv::Mat gt(1, 5, CV_32FC1, cv::Scalar(10.0f));
  cv::Mat pred = (cv::Mat_<float>(1, 5) << 10, 12, 8, 20, 0);
  DepthMetricAccumulator acc;
  for (int i = 0; i < 5; ++i) acc.Add(gt.at<float>(i), pred.at<float>(i));
  const DepthMetrics m = DepthMetrics::From(acc);
  EXPECT_EQ(m.gt_pixels, 5);
  EXPECT_EQ(m.count, 4);
  EXPECT_DOUBLE_EQ(m.coverage, 0.8);
  EXPECT_NEAR(m.abs_rel, (0 + 0.2 + 0.2 + 1.0) / 4, 1e-12);
  EXPECT_NEAR(m.sq_rel, (0 + 0.4 + 0.4 + 10.0) / 4, 1e-12);
  EXPECT_NEAR(m.rmse, std::sqrt((0 + 4 + 4 + 100) / 4.0), 1e-12);
  const double l = std::log(1.2), l2 = std::log(0.8), l3 = std::log(2.0);
  EXPECT_NEAR(m.rmse_log, std::sqrt((l * l + l2 * l2 + l3 * l3) / 4), 1e-12);
  EXPECT_DOUBLE_EQ(m.delta1, 0.5);   // 10 and 12 (10 / 8 = 1.25 is not < 1.25)
  EXPECT_DOUBLE_EQ(m.delta2, 0.75);  // and 8
  EXPECT_DOUBLE_EQ(m.delta3, 0.75);  // 2.0 >= 1.953
}

TEST(DepthQuality, AlignmentRecoversScaleAndShiftWithTwentyPercentOutliers) {
  const double scale = 1.37, shift = 0.85;
  Rng rng(2024);
  cv::Mat gt(120, 160, CV_32FC1), pred(120, 160, CV_32FC1);
  int outliers = 0;
  for (int i = 0; i < gt.rows * gt.cols; ++i) {
    const double g = rng.Uniform(2.0, 80.0);
    gt.at<float>(i) = static_cast<float>(g);
    double p = (g - shift) / scale * (1.0 + rng.Normal(0, 0.005));
    if (rng.Bernoulli(0.2)) {
      p = rng.Uniform(0.5, 120.0);  // Gross outlier.
      ++outliers;
    }
    pred.at<float>(i) = static_cast<float>(p);
  }
  EXPECT_NEAR(outliers / double(gt.rows * gt.cols), 0.2, 0.01);
  DepthAlignmentOptions options;
  const DepthAlignment a = AlignDepth(pred, gt, options);
  EXPECT_TRUE(a.converged) << a.solver_report;
  EXPECT_EQ(a.num_points, 19200);
  EXPECT_NEAR(a.scale, scale, 0.01 * scale);
  EXPECT_NEAR(a.shift, shift, 0.01 * shift);

  // Plain least squares (no robust loss) is pulled away by the outliers: the test data
  // really needs the Cauchy loss.
  options.cauchy_scale = 1e6;
  const DepthAlignment ls = AlignDepth(pred, gt, options);
  EXPECT_GT(std::abs(ls.scale - scale), 0.05 * scale);
}

TEST(DepthQuality, BandsAndAlignedMetricsOfAScaledPrediction) {
  // gt: 5 m, 15 m, 30 m and 60 m quarters; pred = gt / 2 (a pure scale error).
  cv::Mat gt(40, 40, CV_32FC1), pred(40, 40, CV_32FC1);
  for (int r = 0; r < 40; ++r)
    for (int c = 0; c < 40; ++c) {
      const float g = c < 10 ? 5.0f : c < 20 ? 15.0f : c < 30 ? 30.0f : 60.0f;
      gt.at<float>(r, c) = r == 0 ? 0.0f : g;  // A sky row.
      pred.at<float>(r, c) = g / 2;
    }
  DepthQualityOptions options;
  DepthQuality q(options);
  q.AddFrame(0, pred, gt);
  q.AddFrame(1, pred, gt);
  const DepthMetrics raw = DepthMetrics::From(q.raw_all);
  EXPECT_EQ(raw.gt_pixels, 2 * 39 * 40);
  EXPECT_NEAR(raw.abs_rel, 0.5, 1e-9);
  EXPECT_DOUBLE_EQ(raw.delta3, 0.0);  // Ratio 2 >= 1.25^3.
  for (int b = 0; b < 4; ++b) EXPECT_EQ(q.raw_band[b].gt_pixels, 2 * 39 * 10) << b;
  EXPECT_NEAR(DepthMetrics::From(q.raw_band[3]).rmse, 30.0, 1e-5);
  const DepthMetrics aligned = DepthMetrics::From(q.aligned_all);
  EXPECT_LT(aligned.abs_rel, 1e-5);
  EXPECT_DOUBLE_EQ(aligned.delta1, 1.0);
  ASSERT_EQ(q.frames.size(), 2u);
  EXPECT_NEAR(q.frames[0].alignment.scale, 2.0, 1e-6);
  EXPECT_NEAR(q.frames[0].alignment.shift, 0.0, 1e-5);
  const std::string csv = q.SummaryCsv("t0", "front", "noisy");
  EXPECT_NE(csv.find("\nt0,front,noisy,raw,40+,2,780,780,1,0.5,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nt0,front,noisy,aligned,0-10,2,"), std::string::npos) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 11);
}

TEST(DepthQuality, BadOptionsAreInputErrors) {
  DepthQualityOptions o;
  o.band_edges_m = {0, 20, 10};
  EXPECT_THROW(o.Check(), InputError);
  o = DepthQualityOptions();
  o.alignment.cauchy_scale = -1;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace janus
