#include "experiments/keypoint_loss.h"

#include <algorithm>

#include "core/error.h"

namespace F = torch::nn::functional;

namespace janus::experiments {

torch::Tensor KeypointLoss(const torch::Tensor& dense_a, const torch::Tensor& dense_b,
                           const std::vector<int64_t>& cells_a, const std::vector<int64_t>& cells_b,
                           double temperature, double* agreement) {
  JANUS_CHECK_MSG(cells_a.size() == cells_b.size() && cells_a.size() >= 2,
                  "keypoint loss: " << cells_a.size() << " A cells for " << cells_b.size() << " B cells");
  const long n = static_cast<long>(cells_a.size());
  // The distinct B cells and, per correspondence, its B cell's place among them.
  std::vector<int64_t> unique_b = cells_b;
  std::sort(unique_b.begin(), unique_b.end());
  unique_b.erase(std::unique(unique_b.begin(), unique_b.end()), unique_b.end());
  std::vector<int64_t> to_unique(n), sharing(unique_b.size(), 0);
  for (long i = 0; i < n; ++i) {
    to_unique[i] = std::lower_bound(unique_b.begin(), unique_b.end(), cells_b[i]) - unique_b.begin();
    ++sharing[to_unique[i]];
  }
  std::vector<float> share(n);
  for (long i = 0; i < n; ++i) share[i] = 1.0f / static_cast<float>(sharing[to_unique[i]]);
  const torch::Tensor map = torch::tensor(to_unique, torch::kLong);
  const auto logits = [&](const torch::Tensor& dense, const std::vector<int64_t>& cells) {  // [C, m]
    const torch::Tensor x = dense.flatten(1).index_select(1, torch::tensor(cells, torch::kLong));
    return (x - x.mean(1, true)) / (x.std(1, /*unbiased=*/false, /*keepdim=*/true) + 1e-6) / temperature;
  };
  const torch::Tensor la = logits(dense_a, cells_a), lb = logits(dense_b, unique_b);
  const torch::Tensor log_pa = F::log_softmax(la, 1), log_pb = F::log_softmax(lb, 1);
  const torch::Tensor to_b = torch::zeros_like(lb).index_add_(1, map, log_pa.exp());          // A's mass on B's cells.
  const torch::Tensor to_a = log_pb.exp().index_select(1, map) * torch::tensor(share).view({1, n});  // B's on A's.
  {
    torch::NoGradGuard no_grad;
    *agreement = (map.index_select(0, la.argmax(1)) == lb.argmax(1)).to(torch::kFloat32).mean().item<double>();
  }
  return -0.5 * ((to_b * log_pb).sum(1).mean() + (to_a * log_pa).sum(1).mean());
}

}  // namespace janus::experiments
