// The dense InfoNCE of `janus train features`: which cells of the batch's bank are not
// counted as negatives of a sampled cell (TrainFeaturesOptions::dense_exclude_radius).
//
// A sampled cell of A must pick its corresponding cell of B among every cell of every B in the
// batch. The cells right around that target show the next stretch of the same facade (a cell is
// 16 pixels, a window or two), often the same texture: counted as negatives they ask the tensor
// to tell apart what the other view cannot, and push neighbouring cells apart where
// seq2single wants them alike. With a radius r they are left out of the softmax.
#pragma once

#include <cstdint>
#include <vector>

#include <torch/torch.h>

namespace janus::experiments {

// [targets.size(), bank_size] bool: true at the cells of the bank left out for each target,
// the cells of the target's own frame (rows x cols cells, row-major, starting at bank index
// frame_offset) whose row and column both lie within `radius` of the target's, the target
// itself excepted. radius 0: nothing is left out.
torch::Tensor NearTargetMask(const std::vector<int64_t>& targets, long rows, long cols, long radius,
                             long frame_offset, long bank_size);

}  // namespace janus::experiments
