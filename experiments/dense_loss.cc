#include "experiments/dense_loss.h"

#include <algorithm>

#include "core/error.h"

namespace janus::experiments {

torch::Tensor NearTargetMask(const std::vector<int64_t>& targets, long rows, long cols, long radius,
                             long frame_offset, long bank_size) {
  JANUS_CHECK_MSG(rows > 0 && cols > 0 && radius >= 0 && frame_offset >= 0 && frame_offset + rows * cols <= bank_size,
                  "dense loss: a " << rows << " x " << cols << " frame at " << frame_offset << " in a bank of "
                                   << bank_size << ", radius " << radius);
  const long n = static_cast<long>(targets.size());
  torch::Tensor mask = torch::zeros({n, bank_size}, torch::kBool);
  if (radius == 0) return mask;
  auto m = mask.accessor<bool, 2>();
  for (long i = 0; i < n; ++i) {
    JANUS_CHECK_MSG(targets[i] >= 0 && targets[i] < rows * cols, "dense loss: target cell " << targets[i]);
    const long row = targets[i] / cols, col = targets[i] % cols;
    for (long r = std::max(0L, row - radius); r <= std::min(rows - 1, row + radius); ++r)
      for (long c = std::max(0L, col - radius); c <= std::min(cols - 1, col + radius); ++c)
        if (r != row || c != col) m[i][frame_offset + r * cols + c] = true;
  }
  return mask;
}

}  // namespace janus::experiments
