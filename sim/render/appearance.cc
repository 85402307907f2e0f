#include "sim/render/appearance.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/rng.h"

namespace janus::sim {
namespace {

Eigen::Vector3d Lerp(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double t) {
  return a + (b - a) * t;
}

// Standard normal samples, quantised: indexed by 12 random bits.
const std::vector<float>& NormalTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(4096);
    // Inverse CDF at the centre of each of 4096 equal-probability bins (Acklam-free:
    // bisection on erf, done once).
    for (int i = 0; i < 4096; ++i) {
      const double p = (i + 0.5) / 4096.0;
      double lo = -6, hi = 6;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      t[i] = static_cast<float>(0.5 * (lo + hi));
    }
    return t;
  }();
  return table;
}

}  // namespace

Appearance Appearance::FromParams(const ConditionParams& p, const std::string& source) {
  // The parameters, their defaults and ranges are Condition's (sim/condition.h).
  Condition c;
  for (const ConditionParameter& q : ConditionParameters()) {
    const auto it = p.find(q.name);
    if (it != p.end()) c.*q.member = it->second;
    const double v = c.*q.member;
    if (!std::isfinite(v) || v < q.min || v > q.max)
      JANUS_INPUT_ERROR(source << ": condition parameter '" << q.name << "' = " << v
                               << " is outside [" << q.min << ", " << q.max << "]");
  }
  return Appearance(c);
}

Eigen::Vector3d Appearance::SunDirection() const {
  const double el = sun_elevation_deg * M_PI / 180, az = sun_azimuth_deg * M_PI / 180;
  return Eigen::Vector3d(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
}

double Appearance::LightLevel() const { return (1 - night) + night * 0.06; }

Eigen::Vector3d Appearance::ZenithColor() const {
  const Eigen::Vector3d grey(0.72, 0.74, 0.77);
  const Eigen::Vector3d c = Lerp(sky_rgb(), grey, overcast) * std::sqrt(sky_intensity);
  return c.cwiseMin(1.0).cwiseMax(0.0);
}

Eigen::Vector3d Appearance::HorizonColor() const {
  const Eigen::Vector3d grey(0.8, 0.81, 0.83);
  const Eigen::Vector3d c = Lerp(horizon_rgb(), grey, overcast) * std::sqrt(sky_intensity);
  return c.cwiseMin(1.0).cwiseMax(0.0);
}

void PostProcess(const Appearance& a, const Eigen::Matrix3d& K, const cv::Mat& depth,
                 uint64_t noise_seed, cv::Mat* rgb) {
  JANUS_CHECK(rgb->type() == CV_8UC3 && depth.type() == CV_32FC1 && rgb->size() == depth.size());
  const double light_level = a.LightLevel();
  const Eigen::Vector3d air = a.fog_rgb() * light_level;  // RGB
  const float air_bgr[3] = {static_cast<float>(air.z() * 255), static_cast<float>(air.y() * 255),
                            static_cast<float>(air.x() * 255)};
  const float gain = static_cast<float>(a.exposure);
  const float contrast = static_cast<float>(1.0 - 0.15 * a.rain);  // Rain haze.
  const float haze_level = 0.5f * 255.0f * static_cast<float>(light_level);
  const float sigma = static_cast<float>(a.sensor_noise_sigma * 255.0);
  const bool fog = a.fog_density > 0;
  const double fx = K(0, 0), fy = K(1, 1), cx = K(0, 2), cy = K(1, 2);
  constexpr double kSkyDistance = 300.0;  // Metres of fog in front of the sky.
  const std::vector<float>& normal = NormalTable();
  Rng rng(noise_seed);
  uint64_t bits = 0;
  int bits_left = 0;
  auto next_normal = [&]() {
    if (bits_left < 12) {
      bits = rng.Next();
      bits_left = 64;
    }
    const float n = normal[bits & 4095];
    bits >>= 12;
    bits_left -= 12;
    return n;
  };
  std::vector<float> dx(rgb->cols);
  for (int u = 0; u < rgb->cols; ++u) dx[u] = static_cast<float>((u + 0.5 - cx) / fx);
  for (int v = 0; v < rgb->rows; ++v) {
    cv::Vec3b* row = rgb->ptr<cv::Vec3b>(v);
    const float* drow = depth.ptr<float>(v);
    const float dy = static_cast<float>((v + 0.5 - cy) / fy);
    for (int u = 0; u < rgb->cols; ++u) {
      float t = 1.0f;
      if (fog) {
        const double r = drow[u] > 0
                             ? drow[u] * std::sqrt(1.0 + dx[u] * dx[u] + dy * dy)
                             : kSkyDistance;
        t = static_cast<float>(std::exp(-a.fog_density * r));
      }
      for (int c = 0; c < 3; ++c) {
        float x = row[u][c] * t + air_bgr[c] * (1 - t);
        x = (x - haze_level) * contrast + haze_level;
        x *= gain;
        if (sigma > 0) x += sigma * next_normal();
        row[u][c] = static_cast<unsigned char>(std::clamp(std::lround(x), 0L, 255L));
      }
    }
  }
  if (a.rain > 0) {
    // Falling rain: short bright slanted streaks, seeded per frame.
    Rng streaks(DeriveSeed(noise_seed, "rain"));
    const int count = static_cast<int>(a.rain * rgb->cols * rgb->rows / 300.0);
    const float strength = static_cast<float>(0.25 * light_level);
    for (int i = 0; i < count; ++i) {
      const double x0 = streaks.Uniform(0, rgb->cols), y0 = streaks.Uniform(0, rgb->rows);
      const int len = streaks.UniformInt(4, 4 + rgb->rows / 20);
      for (int k = 0; k < len; ++k) {
        const int x = static_cast<int>(x0 + 0.2 * k), y = static_cast<int>(y0) + k;
        if (x < 0 || x >= rgb->cols || y >= rgb->rows) break;
        cv::Vec3b& px = rgb->at<cv::Vec3b>(y, x);
        for (int c = 0; c < 3; ++c) px[c] = static_cast<unsigned char>(px[c] + (255 - px[c]) * strength);
      }
    }
  }
}

}  // namespace janus::sim
