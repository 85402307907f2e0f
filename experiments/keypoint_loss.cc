#include "experiments/keypoint_loss.h"

#include <algorithm>
#include <limits>

#include "core/error.h"

namespace F = torch::nn::functional;

namespace janus::experiments {

namespace {

// Values standardised per channel over the given cells (all when `cells` is undefined), at
// `temperature`: [C, m] logits.
torch::Tensor StandardisedLogits(const torch::Tensor& dense, const torch::Tensor& cells, double temperature) {
  torch::Tensor x = dense.flatten(1);
  if (cells.defined()) x = x.index_select(1, cells);
  return (x - x.mean(1, true)) / (x.std(1, /*unbiased=*/false, /*keepdim=*/true) + 1e-6) / temperature;
}

// The whole-image form: each view's softmax runs over all its cells; the target is the other
// view's distribution over the shared cells (renormalised there) carried through the
// correspondences, so mass a channel puts on cells the other view does not see is what the
// loss removes.
torch::Tensor WholeImageLoss(const torch::Tensor& dense_a, const torch::Tensor& dense_b,
                             const std::vector<int64_t>& cells_a, const std::vector<int64_t>& cells_b,
                             const std::vector<int64_t>& unique_b, const std::vector<int64_t>& to_unique,
                             const std::vector<float>& share, double temperature, double* agreement) {
  const long n = static_cast<long>(cells_a.size());
  const torch::Tensor ia = torch::tensor(cells_a, torch::kLong), ib = torch::tensor(cells_b, torch::kLong);
  const torch::Tensor ub = torch::tensor(unique_b, torch::kLong), map = torch::tensor(to_unique, torch::kLong);
  const torch::Tensor la = StandardisedLogits(dense_a, {}, temperature);  // [C, cells of A]
  const torch::Tensor lb = StandardisedLogits(dense_b, {}, temperature);
  const torch::Tensor log_pa = F::log_softmax(la, 1), log_pb = F::log_softmax(lb, 1);
  const torch::Tensor shared_a = F::softmax(la.index_select(1, ia), 1);  // A's distribution over its shared cells.
  const torch::Tensor shared_b = F::softmax(lb.index_select(1, ub), 1);
  const torch::Tensor to_b = torch::zeros_like(lb).index_add_(1, ib, shared_a);
  const torch::Tensor to_a = torch::zeros_like(la).index_add_(
      1, ia, shared_b.index_select(1, map) * torch::tensor(share).view({1, n}));
  {
    torch::NoGradGuard no_grad;
    std::vector<int64_t> b_of_a(static_cast<size_t>(la.size(1)), -1);
    for (long i = 0; i < n; ++i) b_of_a[cells_a[i]] = cells_b[i];
    const torch::Tensor arg_a = la.argmax(1), arg_b = lb.argmax(1);
    const torch::Tensor mapped = torch::tensor(b_of_a, torch::kLong).index_select(0, arg_a);
    *agreement = (mapped == arg_b).to(torch::kFloat32).mean().item<double>();
  }
  return -0.5 * ((to_b * log_pb).sum(1).mean() + (to_a * log_pa).sum(1).mean());
}

}  // namespace

torch::Tensor KeypointLoss(const torch::Tensor& dense_a, const torch::Tensor& dense_b,
                           const std::vector<int64_t>& cells_a, const std::vector<int64_t>& cells_b,
                           double temperature, double* agreement, bool whole_image) {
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
  if (whole_image) return WholeImageLoss(dense_a, dense_b, cells_a, cells_b, unique_b, to_unique, share, temperature,
                                         agreement);
  const torch::Tensor map = torch::tensor(to_unique, torch::kLong);
  const torch::Tensor la = StandardisedLogits(dense_a, torch::tensor(cells_a, torch::kLong), temperature);
  const torch::Tensor lb = StandardisedLogits(dense_b, torch::tensor(unique_b, torch::kLong), temperature);
  const torch::Tensor log_pa = F::log_softmax(la, 1), log_pb = F::log_softmax(lb, 1);
  const torch::Tensor to_b = torch::zeros_like(lb).index_add_(1, map, log_pa.exp());          // A's mass on B's cells.
  const torch::Tensor to_a = log_pb.exp().index_select(1, map) * torch::tensor(share).view({1, n});  // B's on A's.
  {
    torch::NoGradGuard no_grad;
    *agreement = (map.index_select(0, la.argmax(1)) == lb.argmax(1)).to(torch::kFloat32).mean().item<double>();
  }
  return -0.5 * ((to_b * log_pb).sum(1).mean() + (to_a * log_pa).sum(1).mean());
}

torch::Tensor KeypointSpread(const torch::Tensor& dense, double temperature) {
  const torch::Tensor mean = F::softmax(StandardisedLogits(dense, {}, temperature), 1).mean(0);  // [cells]
  return torch::log(mean.pow(2).sum() * static_cast<double>(mean.size(0)));
}

namespace {
// [P, C, rows, cols] -> [P, C(descriptor), C(keypoint)]: column k is the L2-normalised
// descriptor at channel k's argmax cell.
torch::Tensor KeypointDescriptors(const torch::Tensor& dense) {
  const torch::Tensor flat = dense.flatten(2);  // [P, C, cells]
  const long P = flat.size(0), C = flat.size(1);
  const torch::Tensor cell = flat.detach().argmax(2);  // [P, C]
  const torch::Tensor unit = F::normalize(flat, F::NormalizeFuncOptions().dim(1));
  return unit.gather(2, cell.unsqueeze(1).expand({P, C, C}));
}
}  // namespace

torch::Tensor KeypointFrameLoss(const torch::Tensor& dense_a, const torch::Tensor& dense_ref, double temperature,
                                double* top1, double* margin, const torch::Tensor* valid) {
  const long P = dense_a.size(0), X = dense_ref.size(0), C = dense_a.size(1);
  const torch::Tensor ka = KeypointDescriptors(dense_a), kr = KeypointDescriptors(dense_ref);
  // s[i][x]: A_i against reference-side frame x, the mean over keypoints of their cosines.
  const torch::Tensor s = torch::einsum("idk,xdk->ix", {ka, kr}) / static_cast<double>(C);
  const torch::Tensor ok = valid ? *valid : torch::ones({P, X}, torch::kBool);
  const torch::Tensor target = torch::arange(P, torch::kLong);
  // Each row's scores standardised over its (valid) candidates: seq2single ranks them, so only
  // how far the right one stands out from the spread counts, and shrinking the spread (every
  // frame alike) does not lower the loss.
  auto standardised = [](const torch::Tensor& x, const torch::Tensor& mask) {
    const torch::Tensor m = mask.to(x.scalar_type());
    const torch::Tensor n = m.sum(1, true);
    const torch::Tensor mean = (x * m).sum(1, true) / n;
    const torch::Tensor centred = (x - mean) * m;
    // sqrt(var + eps): a row with one candidate (or all alike) has var 0, where sqrt's gradient is infinite.
    const torch::Tensor z = centred / (centred.pow(2).sum(1, true).div(n) + 1e-10).sqrt();
    return z.masked_fill(mask.logical_not(), -std::numeric_limits<float>::infinity());
  };
  const torch::Tensor a_block = s.slice(1, 0, P);  // The pairs' own B's: B -> A over the P A's.
  const torch::Tensor loss =
      0.5 * (F::cross_entropy(standardised(s, ok) / temperature, target) +
             F::cross_entropy(standardised(a_block.t(), ok.slice(1, 0, P).t()) / temperature, target));
  if (top1 || margin) {
    const torch::Tensor sd = s.detach().masked_fill(ok.logical_not(), -std::numeric_limits<float>::infinity());
    if (top1) {
      const double hits = (sd.argmax(1) == target).sum().item<double>() +
                          (sd.slice(1, 0, P).argmax(0) == target).sum().item<double>();
      *top1 = hits / static_cast<double>(2 * P);
    }
    if (margin) {
      const torch::Tensor m = ok.to(torch::kFloat32);
      const torch::Tensor diag = s.detach().slice(1, 0, P).diagonal();
      const double n_others = m.sum().item<double>() - P;
      const double others = n_others > 0 ? ((s.detach() * m).sum() - diag.sum()).item<double>() / n_others : 0;
      *margin = diag.mean().item<double>() - others;
    }
  }
  return loss;
}

}  // namespace janus::experiments
