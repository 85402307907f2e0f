#include "experiments/half_mean_loss.h"

#include <cmath>

#include "core/error.h"
#include "matcher/learned_net.h"

namespace janus::experiments {

namespace F = torch::nn::functional;

torch::Tensor HalfMeanDescriptors(const torch::Tensor& dense) {
  JANUS_CHECK(dense.dim() == 4 && dense.size(3) >= 2);
  const long cols = dense.size(3), half = cols / 2;
  const auto unit = [](const torch::Tensor& x) { return F::normalize(x, F::NormalizeFuncOptions().dim(1)); };
  const torch::Tensor cells = unit(dense);
  const torch::Tensor left = unit(cells.narrow(3, 0, half).mean({2, 3}));
  const torch::Tensor right = unit(cells.narrow(3, cols - half, half).mean({2, 3}));
  return torch::cat({left, right}, 1) / std::sqrt(2.0);
}

torch::Tensor HalfMeanPlaceLoss(const torch::Tensor& hm, long P, const std::vector<uint8_t>& exchange,
                                const torch::Tensor& valid, double temperature) {
  const long X = hm.size(0) - P;
  JANUS_CHECK(P >= 1 && X >= P && static_cast<long>(exchange.size()) == X);
  JANUS_CHECK(!valid.defined() || (valid.size(0) == P && valid.size(1) == X));
  const torch::Tensor candidates = hm.slice(0, P, P + X);
  const torch::Tensor turn = torch::tensor(exchange, torch::kUInt8).to(torch::kBool).view({X, 1});
  torch::Tensor logits = hm.slice(0, 0, P).mm(torch::where(turn, SwapHalves(candidates), candidates).t()) / temperature;
  if (valid.defined()) logits = logits.masked_fill(valid.logical_not(), -1e9);
  return F::cross_entropy(logits, torch::arange(P, torch::kLong));
}

}  // namespace janus::experiments
