#include "matcher/keypoints.h"

#include <cmath>

#include "core/error.h"

namespace janus {

FrameKeypoints ComputeKeypoints(const TensorView& t) {
  FrameKeypoints kp;
  kp.rows = t.rows;
  kp.cols = t.cols;
  JANUS_CHECK(t.keypoint_channels >= 0 && t.keypoint_channels <= t.channels);
  const int C = t.channels, K = t.KeypointChannels(), n = t.cells();
  kp.channels = K;
  kp.dims = C;
  kp.cell.assign(K, 0);
  kp.inv_norm.assign(n, 0.f);
  std::vector<float> best(K);
  if (n == 0) return kp;
  const float* first = t.Cell(0);
  for (int k = 0; k < K; ++k) best[k] = first[k];
  for (int i = 0; i < n; ++i) {
    const float* v = t.Cell(i);
    double sq = 0;
    for (int k = 0; k < K; ++k) {
      sq += static_cast<double>(v[k]) * v[k];
      if (v[k] > best[k]) {  // strict: the first maximum wins, as numpy.argmax
        best[k] = v[k];
        kp.cell[k] = i;
      }
    }
    for (int k = K; k < C; ++k) sq += static_cast<double>(v[k]) * v[k];
    kp.inv_norm[i] = sq > 0 ? static_cast<float>(1.0 / std::sqrt(sq)) : 0.f;
  }
  // Counting sort of channels by cell.
  std::vector<int32_t> start(n + 1, 0);
  for (int k = 0; k < K; ++k) ++start[kp.cell[k] + 1];
  for (int i = 0; i < n; ++i) start[i + 1] += start[i];
  kp.order.assign(K, 0);
  for (int k = 0; k < K; ++k) kp.order[start[kp.cell[k]]++] = k;
  return kp;
}

void FrameKeypoints::Descriptor(const TensorView& tensor, int k, float* out) const {
  const float* v = tensor.Cell(cell[k]);
  const float s = inv_norm[cell[k]];
  for (int i = 0; i < dims; ++i) out[i] = v[i] * s;
}

namespace {

// Dot product with 16 independent partial sums reduced in a fixed order: the arithmetic is
// the same whatever the vector width the compiler picks.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void DistancesKernel(const float* a_data, const int32_t* a_cell, const float* a_inv,
                     const int32_t* a_order, const float* b_data, const int32_t* b_cell,
                     const float* b_inv, int K, int C, float* out, const float* b_depth,
                     double max_depth_m) {
  // Channels are visited grouped by their cell in `a`, so a's row stays in L1; every out[k]
  // is computed independently, so the order does not change any result.
  for (int i_k = 0; i_k < K; ++i_k) {
    const int k = a_order[i_k];
    if (b_depth && !(b_depth[k] > 0 && static_cast<double>(b_depth[k]) < max_depth_m)) {
      out[k] = 1.f;  // Filtered out by the depth threshold: never read.
      continue;
    }
    const float* a = a_data + static_cast<size_t>(a_cell[k]) * C;
    const float* b = b_data + static_cast<size_t>(b_cell[k]) * C;
    float acc[16] = {0};
    if (i_k + 1 < K) __builtin_prefetch(b_data + static_cast<size_t>(b_cell[a_order[i_k + 1]]) * C);
    int i = 0;
    for (; i + 16 <= C; i += 16)
      for (int j = 0; j < 16; ++j) acc[j] += a[i + j] * b[i + j];
    float tail = 0;
    for (; i < C; ++i) tail += a[i] * b[i];
    for (int w = 8; w >= 1; w /= 2)
      for (int j = 0; j < w; ++j) acc[j] += acc[j + w];
    const float dot = (acc[0] + tail) * a_inv[a_cell[k]] * b_inv[b_cell[k]];
    out[k] = 1.f - dot;
  }
}

}  // namespace

void KeypointDistances(const TensorView& a, const FrameKeypoints& ka, const TensorView& b,
                       const FrameKeypoints& kb, float* out, const float* b_depth,
                       double max_depth_m) {
  JANUS_CHECK(a.channels == b.channels && ka.dims == a.channels && kb.dims == b.channels);
  JANUS_CHECK(ka.channels == a.KeypointChannels() && kb.channels == b.KeypointChannels() && ka.channels == kb.channels);
  JANUS_CHECK(static_cast<int>(ka.order.size()) == ka.channels);
  DistancesKernel(a.data, ka.cell.data(), ka.inv_norm.data(), ka.order.data(), b.data,
                  kb.cell.data(), kb.inv_norm.data(), ka.channels, a.channels, out, b_depth, max_depth_m);
}

cv::Point KeypointPixel(int row, int col, int rows, int cols, int width, int height,
                        const KeypointDepthOptions& options) {
  const double o = options.sample_cell_centre ? 0.5 : 0.0;
  int y = static_cast<int>(std::floor((row + o) * height / rows));
  int x = static_cast<int>(std::floor((col + o) * width / cols));
  if (y >= height) y = height - 1;
  if (x >= width) x = width - 1;
  return {x, y};
}

std::vector<float> KeypointDepths(const FrameKeypoints& kp, const cv::Mat& depth,
                                  const KeypointDepthOptions& options, const std::string& what,
                                  cv::Size expected_size) {
  if (depth.empty() || depth.type() != CV_32FC1)
    JANUS_INPUT_ERROR(what << ": depth map must be single-channel float32 metres");
  if (expected_size.width > 0 && depth.size() != expected_size)
    JANUS_INPUT_ERROR(what << ": depth map is " << depth.cols << "x" << depth.rows
                           << " (W x H), expected " << expected_size.width << "x"
                           << expected_size.height << " (the image size)");
  if (depth.rows < kp.rows || depth.cols < kp.cols)
    JANUS_INPUT_ERROR(what << ": depth map " << depth.cols << "x" << depth.rows
                           << " is smaller than the feature grid " << kp.cols << "x" << kp.rows);
  std::vector<float> out(kp.channels);
  for (int k = 0; k < kp.channels; ++k) {
    const cv::Point p =
        KeypointPixel(kp.Row(k), kp.Col(k), kp.rows, kp.cols, depth.cols, depth.rows, options);
    const float d = depth.at<float>(p.y, p.x);
    if (!std::isfinite(d) || d < 0)
      JANUS_INPUT_ERROR(what << ": depth " << d << " at pixel (x=" << p.x << ", y=" << p.y
                             << "). Violated constraint: finite and >= 0 (0 = no return)");
    out[k] = d;
  }
  return out;
}

}  // namespace janus
