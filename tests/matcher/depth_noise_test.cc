#include "matcher/depth/depth_noise.h"

#include <cmath>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/options.h"
#include "core/rng.h"

namespace janus {
namespace {

// A large frame of depths spread uniformly over [lo, hi] metres, a tenth of it sky (0).
cv::Mat RampDepth(int rows, int cols, double lo, double hi) {
  cv::Mat d(rows, cols, CV_32FC1);
  Rng rng(99);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      d.at<float>(r, c) = r < rows / 10 ? 0.0f : static_cast<float>(rng.Uniform(lo, hi));
  return d;
}

struct Stats {
  double mean = 0, std = 0;
  long n = 0;
};
Stats Of(const std::vector<double>& v) {
  Stats s;
  s.n = static_cast<long>(v.size());
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(s.std / (s.n - 1));
  return s;
}

DepthNoiseModelOptions Model(const std::string& type, double severity) {
  DepthNoiseModelOptions m;
  m.type = type;
  m.severity = severity;
  return m;
}

const DepthNoiseFrame kFrame{/*focal_px=*/500.0, /*baseline_m=*/0.54};

TEST(DepthNoise, MultiplicativeGaussianRelativeErrorHasSigma) {
  const cv::Mat gt = RampDepth(400, 500, 2, 80);
  for (double sigma : {0.02, 0.1, 0.2}) {
    cv::Mat d = gt.clone();
    ApplyDepthNoiseModel(Model("multiplicative_gaussian", sigma), kFrame, 7, &d);
    std::vector<double> rel;
    for (int i = 0; i < gt.rows * gt.cols; ++i) {
      const float g = gt.at<float>(i), p = d.at<float>(i);
      if (g <= 0) {
        EXPECT_EQ(p, 0.0f);  // Sky stays sky.
        continue;
      }
      if (p > 0) rel.push_back((p - g) / g);
    }
    const Stats s = Of(rel);
    EXPECT_NEAR(s.std, sigma, 0.05 * sigma) << sigma;
    EXPECT_NEAR(s.mean, 0.0, 0.05 * sigma) << sigma;
    EXPECT_GT(s.n, 170000);
  }
}

// 400 x 500 depth of two bands of constant depth: 10 m (left half) and 30 m (right half).
cv::Mat NearAndFarBands() {
  cv::Mat gt(400, 500, CV_32FC1, cv::Scalar(30.0f));
  gt.colRange(0, 250).setTo(10.0f);
  return gt;
}

// Errors of a noise model applied to NearAndFarBands() (seed `seed`): per pixel in the space
// the model is defined in (`to_space`(noisy) - `to_space`(gt)), and of the depth itself per
// band (noisy - gt, divided by gt when `relative`). Every noisy depth must stay positive.
struct BandErrors {
  std::vector<double> in_space, near, far;
};
BandErrors NoisyBands(const DepthNoiseModelOptions& model, uint64_t seed, const std::function<double(double)>& to_space,
                      bool relative) {
  const cv::Mat gt = NearAndFarBands();
  cv::Mat d = gt.clone();
  ApplyDepthNoiseModel(model, kFrame, seed, &d);
  BandErrors e;
  for (int i = 0; i < gt.rows * gt.cols; ++i) {
    const double g = gt.at<float>(i), p = d.at<float>(i);
    EXPECT_GT(p, 0) << "pixel " << i;
    if (p <= 0) return e;
    e.in_space.push_back(to_space(p) - to_space(g));
    (g < 20 ? e.near : e.far).push_back(relative ? (p - g) / g : p - g);
  }
  return e;
}

TEST(DepthNoise, DisparityGaussianHasSigmaInDisparityAndGrowsWithDepthSquared) {
  const double sigma = 0.5, fb = kFrame.focal_px * kFrame.baseline_m;
  // Disparities of 27 and 9 px stay positive with sigma 0.5.
  const BandErrors e =
      NoisyBands(Model("disparity_gaussian", sigma), 3, [fb](double z) { return fb / z; }, false);
  EXPECT_NEAR(Of(e.in_space).std, sigma, 0.05 * sigma);
  // First-order depth error: sigma * z^2 / (f b).
  EXPECT_NEAR(Of(e.near).std, sigma * 100 / fb, 0.05 * sigma * 100 / fb);
  EXPECT_NEAR(Of(e.far).std, sigma * 900 / fb, 0.08 * sigma * 900 / fb);
  EXPECT_GT(Of(e.far).std / Of(e.near).std, 8.0);  // ~ (30/10)^2 = 9
}

TEST(DepthNoise, InverseDepthGaussianHasSigmaInInverseDepth) {
  const double sigma = 0.004;  // 1/m
  const BandErrors e = NoisyBands(Model("inverse_depth_gaussian", sigma), 5, [](double z) { return 1 / z; }, true);
  EXPECT_NEAR(Of(e.in_space).std, sigma, 0.05 * sigma);
  EXPECT_NEAR(Of(e.near).std, sigma * 10, 0.05 * sigma * 10);  // Relative error ~ z sigma.
  EXPECT_NEAR(Of(e.far).std, sigma * 30, 0.08 * sigma * 30);
}

TEST(DepthNoise, RangeLimitClampsFarDepth) {
  const cv::Mat gt = RampDepth(100, 100, 1, 200);
  cv::Mat d = gt.clone();
  ApplyDepthNoiseModel(Model("range_limit", 80), kFrame, 0, &d);
  for (int i = 0; i < gt.rows * gt.cols; ++i)
    ASSERT_EQ(d.at<float>(i), std::min(gt.at<float>(i), 80.0f));
  EXPECT_THROW(Model("range_limit", 0).Check(), InputError);
}

TEST(DepthNoise, ScaleIsOneFactorPerFrameWithLogSigma) {
  const double sigma = 0.15;
  const cv::Mat gt = RampDepth(8, 8, 1, 50);
  std::vector<double> log_factors;
  for (int f = 0; f < 4000; ++f) {
    cv::Mat d = gt.clone();
    ApplyDepthNoiseModel(Model("scale", sigma), kFrame, DepthNoiseFrameSeed(1, "t", "front", f), &d);
    const double k = d.at<float>(7, 7) / gt.at<float>(7, 7);
    for (int i = 8; i < 64; ++i) ASSERT_NEAR(d.at<float>(i) / gt.at<float>(i), k, 1e-5 * k);
    log_factors.push_back(std::log(k));
  }
  EXPECT_NEAR(Of(log_factors).std, sigma, 0.05 * sigma);
  EXPECT_NEAR(Of(log_factors).mean, 0.0, 0.05 * sigma);
}

TEST(DepthNoise, EdgeBleedingSmearsExactlyWithinRadiusOfADiscontinuity) {
  for (int radius : {1, 3}) {
    // A vertical step from 5 m (left) to 20 m (right) at column 30.
    cv::Mat gt(20, 60, CV_32FC1);
    for (int r = 0; r < 20; ++r)
      for (int c = 0; c < 60; ++c) gt.at<float>(r, c) = c < 30 ? 5.0f : 20.0f;
    cv::Mat d = gt.clone();
    ApplyDepthNoiseModel(Model("edge_bleeding", radius), kFrame, 0, &d);
    for (int r = 0; r < 20; ++r)
      for (int c = 0; c < 60; ++c) {
        const float g = gt.at<float>(r, c), p = d.at<float>(r, c);
        if (c >= 30 - radius && c < 30 + radius) {
          // The window straddles the step: strictly between the two sides.
          EXPECT_GT(p, 5.0f) << r << "," << c;
          EXPECT_LT(p, 20.0f) << r << "," << c;
          const int left = std::max(0, 30 - (c - radius));
          const double expected = (5.0 * left + 20.0 * (2 * radius + 1 - left)) / (2 * radius + 1);
          EXPECT_NEAR(p, expected, 1e-4);
        } else {
          EXPECT_EQ(p, g) << r << "," << c;
        }
      }
  }
}

TEST(DepthNoise, EdgeBleedingIgnoresMissingDepth) {
  cv::Mat gt(10, 10, CV_32FC1, cv::Scalar(8.0f));
  gt.rowRange(0, 5).setTo(0.0f);  // Sky above a wall: no depth to smear.
  cv::Mat d = gt.clone();
  ApplyDepthNoiseModel(Model("edge_bleeding", 2), kFrame, 0, &d);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(d.at<float>(i), gt.at<float>(i));
}

TEST(DepthNoise, HolesRemoveTheirFractionOfValidPixels) {
  const cv::Mat gt = RampDepth(300, 400, 1, 60);
  const int valid = cv::countNonZero(gt);
  for (double p : {0.05, 0.3}) {
    cv::Mat d = gt.clone();
    ApplyDepthNoiseModel(Model("holes", p), kFrame, 11, &d);
    const double removed = 1.0 - static_cast<double>(cv::countNonZero(d)) / valid;
    const double sd = std::sqrt(p * (1 - p) / valid);
    EXPECT_NEAR(removed, p, 4 * sd) << p;
    for (int i = 0; i < gt.rows * gt.cols; ++i)
      if (d.at<float>(i) > 0) {
        ASSERT_EQ(d.at<float>(i), gt.at<float>(i));
      }
  }
}

TEST(DepthNoise, QuantisationErrorIsUniformOverOneStep) {
  const cv::Mat gt = RampDepth(300, 400, 1, 60);
  for (double q : {0.25, 2.0}) {
    cv::Mat d = gt.clone();
    ApplyDepthNoiseModel(Model("quantisation", q), kFrame, 0, &d);
    std::vector<double> err;
    for (int i = 0; i < gt.rows * gt.cols; ++i) {
      const double g = gt.at<float>(i), p = d.at<float>(i);
      if (g <= 0) continue;
      ASSERT_NEAR(std::fmod(p / q + 1e-6, 1.0), 0.0, 1e-4);  // On the grid.
      if (g > q) {  // Depths below q / 2 would round to 0 and are lifted to q instead.
        ASSERT_LE(std::abs(p - g), q / 2 + 1e-5);
        err.push_back(p - g);
      }
    }
    EXPECT_NEAR(Of(err).std, q / std::sqrt(12.0), 0.05 * q / std::sqrt(12.0));
  }
}

TEST(DepthNoise, ChainIsDeterministicPerFrameWhateverTheOrder) {
  DepthNoiseOptions options;
  options.preset = "monocular-like";
  options.seed = 5;
  const cv::Mat gt = RampDepth(40, 50, 1, 60);
  const cv::Mat a3 = ApplyDepthNoise(options, kFrame, "t0", "front", 3, gt);
  const cv::Mat a4 = ApplyDepthNoise(options, kFrame, "t0", "front", 4, gt);
  const cv::Mat b4 = ApplyDepthNoise(options, kFrame, "t0", "front", 4, gt);  // Other order.
  const cv::Mat b3 = ApplyDepthNoise(options, kFrame, "t0", "front", 3, gt);
  EXPECT_EQ(cv::norm(a3, b3, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a4, b4, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a3, a4, cv::NORM_INF), 0.0);
  const cv::Mat other = ApplyDepthNoise(options, kFrame, "t1", "front", 3, gt);
  EXPECT_GT(cv::norm(a3, other, cv::NORM_INF), 0.0);
  EXPECT_EQ(options.ResolvedModels().size(), 5u);
}

TEST(DepthNoise, BadOptionsAreInputErrors) {
  EXPECT_THROW(Model("gaussian_blur", 1).Check(), InputError);
  EXPECT_THROW(Model("multiplicative_gaussian", -0.1).Check(), InputError);
  EXPECT_THROW(Model("holes", 1.5).Check(), InputError);
  EXPECT_THROW(Model("edge_bleeding", 1.5).Check(), InputError);
  EXPECT_THROW(Model("quantisation", std::nan("")).Check(), InputError);
  try {
    Model("multiplicative_gaussian", -0.1).Check();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "DepthNoiseModelOptions::severity = -0.1. Violated constraint: severity >= 0");
  }
  DepthNoiseOptions o;
  o.preset = "monocular_like";
  try {
    o.Check();
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'monocular-like'"), std::string::npos)
        << e.what();
  }
}

TEST(DepthNoise, YamlErrorsNameTheLine) {
  const YAML::Node node = LoadYamlString(
      "preset: monocular-like\nmodels:\n  - {type: holes, severity: 0.1}\n"
      "  - type: multiplicative_gaussian\n    severity: -2\n",
      "noise.yaml");
  YamlMap map(node, "noise.yaml", "noisy");
  DepthNoiseOptions o;
  try {
    ReadDepthNoiseOptions(&map, &o);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("noise.yaml:5: key 'noisy.models[1].severity'"),
              std::string::npos)
        << e.what();
  }
  const YAML::Node good =
      LoadYamlString("seed: 9\nmodels:\n  - {type: holes, severity: 0.1}\n", "ok.yaml");
  YamlMap gmap(good, "ok.yaml");
  ReadDepthNoiseOptions(&gmap, &o);
  gmap.Finish();
  EXPECT_EQ(o.seed, 9u);
  ASSERT_EQ(o.models.size(), 1u);
  EXPECT_EQ(o.models[0].type, "holes");
}

}  // namespace
}  // namespace janus
