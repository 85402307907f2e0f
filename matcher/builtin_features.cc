#include "matcher/builtin_features.h"

#include <cmath>
#include <sstream>

#include <Eigen/Core>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/options.h"
#include "core/rng.h"

namespace janus {

void BuiltinFeatureOptions::Read(YamlMap& map, const std::filesystem::path&) { GetYamlFields(&map, this); }

void BuiltinFeatureOptions::Emit(YAML::Emitter& e) const { EmitYamlFields(e, *this); }

void BuiltinFeatureOptions::Check() const {
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, channels, channels >= 1);
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, stride, stride >= 2);
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, working_width, working_width == 0 || working_width >= 16);
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, pyramid_levels, pyramid_levels >= 1 && pyramid_levels <= 6);
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, orientations, orientations >= 1 && orientations <= 32);
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, filter, filter == "gabor" || filter == "dog");
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, colour_weight, colour_weight >= 0);
}

std::string BuiltinFeatureOptions::ConfigString() const {
  std::ostringstream s;
  s << "builtin;v1;C=" << channels << ";stride=" << stride << ";width=" << working_width
    << ";levels=" << pyramid_levels << ";orient=" << orientations << ";filter=" << filter
    << ";colour=" << colour << ";cw=" << colour_weight << ";seed=" << seed;
  return s.str();
}

void RegisterBuiltinFeatures() {
  RegisterFeatureExtractor<BuiltinFeatureOptions>();
}

namespace {

// Max over the cells of a rows x cols grid laid over `map` (cell bounds floor(i * h / rows)).
// Writes out[(r * cols + c) * dims + offset].
void MaxPool(const cv::Mat& map, int rows, int cols, float* out, int dims, int offset, bool negate) {
  const int h = map.rows, w = map.cols;
  for (int r = 0; r < rows; ++r) {
    const int y0 = std::min(h - 1, r * h / rows);
    const int y1 = std::max(y0 + 1, std::min(h, (r + 1) * h / rows));
    for (int c = 0; c < cols; ++c) {
      const int x0 = std::min(w - 1, c * w / cols);
      const int x1 = std::max(x0 + 1, std::min(w, (c + 1) * w / cols));
      float m = 0;  // half-wave: negative parts are 0
      for (int y = y0; y < y1; ++y) {
        const float* row = map.ptr<float>(y);
        if (negate) {
          for (int x = x0; x < x1; ++x) m = std::max(m, -row[x]);
        } else {
          for (int x = x0; x < x1; ++x) m = std::max(m, row[x]);
        }
      }
      out[(static_cast<size_t>(r) * cols + c) * dims + offset] = m;
    }
  }
}

// Square root then L2 over out[cell * dims + [begin, end)], scaled by `weight`.
void SqrtL2(float* v, int n, float weight) {
  double sq = 0;
  for (int i = 0; i < n; ++i) {
    v[i] = std::sqrt(std::max(v[i], 0.f));
    sq += static_cast<double>(v[i]) * v[i];
  }
  const float s = sq > 0 ? static_cast<float>(weight / std::sqrt(sq)) : 0.f;
  for (int i = 0; i < n; ++i) v[i] *= s;
}

cv::Mat Kernel1D(double sigma, int radius, int derivative) {
  cv::Mat k(1, 2 * radius + 1, CV_32F);
  for (int i = -radius; i <= radius; ++i) {
    const double g = std::exp(-0.5 * i * i / (sigma * sigma));
    double v = g;
    if (derivative == 1) v = -i / (sigma * sigma) * g;
    if (derivative == 2) v = (i * i / (sigma * sigma) - 1) / (sigma * sigma) * g;
    k.at<float>(0, i + radius) = static_cast<float>(v);
  }
  return k;
}

}  // namespace

BuiltinFeatureExtractor::BuiltinFeatureExtractor(const BuiltinFeatureOptions& options)
    : options_(options) {
  options_.Check();
  const int O = options_.orientations;
  texture_dims_ = options_.pyramid_levels * O * 4;
  raw_dims_ = texture_dims_ + 4;
  if (options_.filter == "gabor") {
    const double lambda = 4, sigma = 0.56 * lambda, gamma = 0.5;
    for (int o = 0; o < O; ++o) {
      const double theta = o * CV_PI / O;
      for (int part = 0; part < 2; ++part) {
        cv::Mat k = cv::getGaborKernel(cv::Size(29, 29), sigma, theta, lambda, gamma,
                                       part == 0 ? 0 : CV_PI / 2, CV_32F);
        k -= cv::mean(k)[0];
        k /= cv::norm(k);
        (part == 0 ? even_ : odd_).push_back(k);
      }
    }
  }
  // Fixed seeded Gaussian projection (entries N(0, 1/raw_dims)).
  Rng rng(DeriveSeed(options_.seed, "builtin_projection"));
  projection_.resize(static_cast<size_t>(options_.channels) * raw_dims_);
  const double s = 1.0 / std::sqrt(static_cast<double>(raw_dims_));
  for (auto& v : projection_) v = static_cast<float>(rng.Normal(0, s));
}

DenseTensor BuiltinFeatureExtractor::Extract(const cv::Mat& image) const {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    JANUS_INPUT_ERROR("builtin features: image must be 8-bit grey or BGR, got type " << image.type());
  const int H = image.rows, W = image.cols;
  const int rows = std::max(1, H / options_.stride), cols = std::max(1, W / options_.stride);
  cv::Mat bgr;
  if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  else bgr = image;
  bool colour = options_.colour && image.channels() == 3;
  if (colour) {  // a 3-channel image whose channels are all equal is grey
    std::vector<cv::Mat> ch;
    cv::split(bgr, ch);
    colour = cv::countNonZero(ch[0] != ch[1]) > 0 || cv::countNonZero(ch[1] != ch[2]) > 0;
  }
  const double scale = options_.working_width > 0 ? static_cast<double>(options_.working_width) / W : 1.0;
  const int ww = std::max(16, static_cast<int>(std::lround(W * scale)));
  const int wh = std::max(16, static_cast<int>(std::lround(H * scale)));
  cv::Mat work;
  cv::resize(bgr, work, cv::Size(ww, wh), 0, 0, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  work.convertTo(work, CV_32FC3, 1.0 / 255);
  cv::Mat grey;
  cv::cvtColor(work, grey, cv::COLOR_BGR2GRAY);

  const int D = raw_dims_, O = options_.orientations;
  std::vector<float> raw(static_cast<size_t>(rows) * cols * D, 0.f);
  cv::Mat level = grey;
  cv::Mat e, o;
  for (int l = 0; l < options_.pyramid_levels; ++l) {
    if (l > 0) {
      cv::Mat down;
      cv::pyrDown(level, down);
      level = down;
    }
    // DoG basis (separable) for steering.
    cv::Mat gx, gy, gxx, gyy, gxy;
    if (options_.filter == "dog") {
      const double sigma = 1.5;
      const int radius = 6;  // 13 x 13
      const cv::Mat g0 = Kernel1D(sigma, radius, 0), g1 = Kernel1D(sigma, radius, 1),
                    g2 = Kernel1D(sigma, radius, 2);
      cv::sepFilter2D(level, gx, CV_32F, g1, g0, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
      cv::sepFilter2D(level, gy, CV_32F, g0, g1, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
      cv::sepFilter2D(level, gxx, CV_32F, g2, g0, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
      cv::sepFilter2D(level, gyy, CV_32F, g0, g2, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
      cv::sepFilter2D(level, gxy, CV_32F, g1, g1, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
    }
    for (int t = 0; t < O; ++t) {
      if (options_.filter == "gabor") {
        cv::filter2D(level, e, CV_32F, even_[t], cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
        cv::filter2D(level, o, CV_32F, odd_[t], cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
      } else {
        const double th = t * CV_PI / O, c = std::cos(th), s = std::sin(th);
        o = c * gx + s * gy;
        e = (c * c) * gxx + (2 * c * s) * gxy + (s * s) * gyy;
      }
      const int base = (l * O + t) * 4;
      MaxPool(e, rows, cols, raw.data(), D, base + 0, false);
      MaxPool(e, rows, cols, raw.data(), D, base + 1, true);
      MaxPool(o, rows, cols, raw.data(), D, base + 2, false);
      MaxPool(o, rows, cols, raw.data(), D, base + 3, true);
    }
  }
  if (colour) {
    cv::Mat blurred;
    cv::GaussianBlur(work, blurred, cv::Size(0, 0), 2.0, 2.0, cv::BORDER_REFLECT);
    std::vector<cv::Mat> ch;
    cv::split(blurred, ch);  // B, G, R
    const cv::Mat o1 = (ch[2] - ch[1]) * (1.0 / std::sqrt(2.0));
    const cv::Mat o2 = (ch[2] + ch[1] - 2 * ch[0]) * (1.0 / std::sqrt(6.0));
    MaxPool(o1, rows, cols, raw.data(), D, texture_dims_ + 0, false);
    MaxPool(o1, rows, cols, raw.data(), D, texture_dims_ + 1, true);
    MaxPool(o2, rows, cols, raw.data(), D, texture_dims_ + 2, false);
    MaxPool(o2, rows, cols, raw.data(), D, texture_dims_ + 3, true);
  }
  for (int i = 0; i < rows * cols; ++i) {
    float* v = raw.data() + static_cast<size_t>(i) * D;
    SqrtL2(v, texture_dims_, 1.f);
    SqrtL2(v + texture_dims_, 4, static_cast<float>(options_.colour_weight));
  }
  // Projection: out (cells x C) = raw (cells x D) * P^T, then ReLU and square root.
  DenseTensor out(rows, cols, options_.channels, options_.stride);
  using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::Map<const RowMat> R(raw.data(), rows * cols, D);
  Eigen::Map<const RowMat> P(projection_.data(), options_.channels, D);
  Eigen::Map<RowMat> Y(out.data.data(), rows * cols, options_.channels);
  Y.noalias() = R * P.transpose();
  for (auto& v : out.data) v = v > 0 ? std::sqrt(v) : 0.f;
  return out;
}

}  // namespace janus
