// Dense feature tensors: rows x cols x C float32, row-major (channel fastest).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace janus {

// A read-only view of a rows x cols x channels float32 tensor, channel fastest:
// element (r, c, k) is data[(r * cols + c) * channels + k]. Non-owning (it may point into
// a memory-mapped feature store).
struct TensorView {
  const float* data = nullptr;  // rows * cols * channels floats.
  int rows = 0;                 // Grid rows.
  int cols = 0;                 // Grid columns.
  int channels = 0;             // Channels C.
  int stride = 16;              // Input pixels per grid cell (conv5 of VGG: 16).
  // Channels whose argmax cells are keypoints: the first keypoint_channels (0: all). The
  // channels after them only extend every keypoint's descriptor (a learned model's
  // cell_context_weight and cell_half_mean_weight: the colours and the mean cell of the cell's
  // image half).
  int keypoint_channels = 0;

  int cells() const { return rows * cols; }
  size_t size() const { return static_cast<size_t>(rows) * cols * channels; }
  int KeypointChannels() const { return keypoint_channels > 0 ? keypoint_channels : channels; }
  // The C-vector of cell (r, c).
  const float* Cell(int r, int c) const { return data + (static_cast<size_t>(r) * cols + c) * channels; }
  const float* Cell(int index) const { return data + static_cast<size_t>(index) * channels; }
  float At(int r, int c, int k) const { return Cell(r, c)[k]; }
};

// An owning tensor.
struct DenseTensor {
  int rows = 0;             // Grid rows.
  int cols = 0;             // Grid columns.
  int channels = 0;         // Channels C.
  int stride = 16;          // Input pixels per grid cell.
  int keypoint_channels = 0;  // As TensorView::keypoint_channels (0: all).
  std::vector<float> data;  // rows * cols * channels, channel fastest.

  DenseTensor() = default;
  DenseTensor(int rows, int cols, int channels, int stride = 16)
      : rows(rows), cols(cols), channels(channels), stride(stride),
        data(static_cast<size_t>(rows) * cols * channels, 0.f) {}

  int cells() const { return rows * cols; }
  size_t size() const { return data.size(); }
  float* Cell(int r, int c) { return data.data() + (static_cast<size_t>(r) * cols + c) * channels; }
  const float* Cell(int r, int c) const { return View().Cell(r, c); }
  float& At(int r, int c, int k) { return Cell(r, c)[k]; }
  float At(int r, int c, int k) const { return View().At(r, c, k); }
  TensorView View() const { return TensorView{data.data(), rows, cols, channels, stride, keypoint_channels}; }
};

// InputError "<what>: tensor shape RxCxK differs from RxCxK" when the grids or channel
// counts of two tensors differ (all tensors of a matching run must agree).
void CheckSameShape(const TensorView& a, const TensorView& b, const std::string& what);

// "30x40x256"
std::string ShapeString(const TensorView& t);

}  // namespace janus
