// The keypoint loss of `janus train features` (TrainFeaturesOptions::keypoint.weight).
//
// seq2single's keypoint k of a frame is the argmax of channel k (paper III-A), and a query
// keypoint helps only where the reference's keypoint of the same channel lies on the same
// surface; the descriptor losses (cell InfoNCE, frame loss) leave where each channel peaks
// to chance. This loss trains it: over the cells a pair's two views share (A's corresponded
// cells and the B cells they map to), each channel's values are standardised (mean 0, sd 1
// over those cells) and softmaxed at a temperature; A's distribution carried to B through
// the correspondences must predict B's (cross-entropy), and B's carried back to A (shared
// evenly among the A cells that map to one B cell) A's. Both sides learn, so it is low only
// when both views peak, at corresponding cells.
#pragma once

#include <cstdint>
#include <vector>

#include <torch/torch.h>

namespace janus::experiments {

// dense_a, dense_b: [C, rows, cols] tensors of the pair's two views; cells_a[i] (distinct,
// row-major) corresponds to cells_b[i]. Returns the loss (mean over channels of the two
// directions' cross-entropies, halved) and, in *agreement, the share of channels whose
// argmax over A's shared cells maps onto their argmax over B's.
// whole_image: each view's softmax (and standardisation) runs over all its cells, as
// seq2single's argmax does, and the target is the other view's distribution over the shared
// cells, renormalised there and carried through the correspondences: mass on cells the other
// view does not see counts against it, so each channel's peak over the whole image is pulled
// onto what both views show. *agreement is then the share of channels whose argmax over the
// whole of A maps onto the argmax over the whole of B.
torch::Tensor KeypointLoss(const torch::Tensor& dense_a, const torch::Tensor& dense_b,
                           const std::vector<int64_t>& cells_a, const std::vector<int64_t>& cells_b,
                           double temperature, double* agreement, bool whole_image = false);

// How much one view's channels peak on the same cells: with P the per-channel softmax over all
// cells (values standardised per channel, at `temperature`) and m its mean over channels,
// log(cells x sum of m^2): 0 when the channels' mass together covers every cell evenly,
// log(cells) when every channel peaks on one and the same cell. The keypoint loss alone can
// put many channels' peaks on the few cells both views tend to show (measured: the bound of
// perfect descriptors at those keypoints falls from 0.9 to 0.5); this keeps them apart.
// dense: [C, rows, cols].
torch::Tensor KeypointSpread(const torch::Tensor& dense, double temperature);

// seq2single's own comparison of two frames as a loss (TrainFeaturesOptions::keypoint.frame_weight):
// s(x, y) = the mean over channels k of the cosine of the descriptors (the whole C-vector of a
// cell, L2-normalised) at channel k's argmax cell in frame x and in frame y, every keypoint,
// l = 1. Pair p's views dense_a[p], dense_b[p] ([P, C, rows, cols] each) show one place, the
// other pairs other places (the batch keeps them apart); A's s must rank its own B first
// among the batch's B's and B's its A (cross-entropy, both ways, halved, of each row's s
// standardised over its P candidates, divided by `temperature`: a raw s at 0.02 was lowered
// by making every frame alike, the cosine of unrelated cells rising 0.48 -> 0.62 in 50 steps).
// Where each channel peaks is taken as it is (the argmax has no gradient): the loss trains
// the descriptors at the keypoints. On a model trained with the cell InfoNCE alone the
// covisible frame's s exceeds far frames' by 0.01-0.03 against a spread of 0.03 between
// frames (janus oracle-bound, keypoint_cosine_*), so seq2single cannot rank it.
// dense_ref holds the P B's, then any further reference-side frames (negatives of the same
// view as a pair's B, nearer than the other pairs: --keypoint-frame-near-negatives); `valid`
// ([P, X] bool, X = dense_ref.size(0)) says which of them are candidates for each A (the
// positive and frames far enough from A), all when null. B -> A runs over the P A's.
// *top1: share of the 2P rows whose highest s is their own pair's; *margin: mean s of the
// pairs minus mean s of the other valid combinations. Needs P >= 2.
torch::Tensor KeypointFrameLoss(const torch::Tensor& dense_a, const torch::Tensor& dense_ref, double temperature,
                                double* top1, double* margin, const torch::Tensor* valid = nullptr);

}  // namespace janus::experiments
