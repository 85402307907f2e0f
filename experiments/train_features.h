// `janus train features`: learns the dense tensor and the global head of a LearnedModel
// (matcher/learned_model.h) from rendered datasets, with exact supervision across opposing
// viewpoints (docs/learning.md).
//
// Each step samples pairs of frames (A, B) of one training dataset, mostly a front view and
// a rear view of another traverse (other condition) whose cameras look in opposite
// directions, within max_pair_distance_m of each other, with at least min_correspondences
// ground-truth cell correspondences (analysis/correspondence.h: depth, poses, calibration,
// occlusion check). Losses:
//  - dense InfoNCE: every sampled cell of A must pick its corresponding cell of B among all
//    cells of every B in the batch (and B -> A), on L2-normalised cell vectors;
//  - place InfoNCE: A's global descriptor must pick B's among the batch's B (and B -> A);
//    the other pairs of a batch lie far apart, so they are the negatives. With the
//    image_halves head each B is compared in its pair's orientation (its halves exchanged
//    when the pair's cameras look in opposite directions); optionally with hard negatives
//    mined from a bank of every training frame's descriptor (hard_negatives);
//  - optionally the frame loss (frame.weight, experiments/frame_loss.h): seq2single's
//    decision, A's pair's B against other frames of B's view, by the mean best cosine of A's
//    cells to each frame's near cells.
// Augmentation: brightness, contrast, saturation, gamma, noise, blur; optionally B mirrored.
// Determinism: pair sampling and augmentation come from janus's own Rng seeded by (seed,
// step), so a run and its resumed continuation see the same batches; libtorch's CPU
// reductions (backward of convolutions) may differ in the last bits between thread counts,
// so weights are reproducible for a seed at a fixed thread count only.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "experiments/train_run.h"
#include "matcher/learned_model.h"

namespace janus::experiments {

// Hard negatives for the place loss (image_halves and facade_colour heads): each pair adds
// the `count` frames of B's view (same traverse, camera and condition as B) lying at least
// distance_m from A that the bank (TrainFeaturesOptions::bank_every) scores most similar to
// A, in the pair's orientation, as extra negatives of A. count 0 = off (only the batch's
// other pairs are negatives).
struct HardNegativeOptions {
  int count = 0;             // Per pair; 0 = off.
  double distance_m = 100;   // From A, at least.
};

// Where the image_halves or facade_colour branch should look, supervised from the ground
// truth: the branch's per-cell pooling weight (its logit before softplus) is trained with
// binary cross-entropy towards the share of the cell's pixels that show a building closer
// than depth_m (GT labels and depth), weighted by `weight`. The near facades are what
// identify a place across opposing views (docs/learning.md: their colours alone find 84 % of
// summer queries on the validation world). weight 0 = off (the weight is learned from the
// place loss alone). Needs labels in every training dataset.
struct AttentionOptions {
  double weight = 0;    // 0 = off.
  double depth_m = 30;  // Buildings closer than this are where the branch should look.
  // In training the branch pools with the ground-truth targets themselves (plus 0.02, so a
  // half without near building still has a descriptor) rather than with its learned
  // weights, which the attention loss still trains and inference uses. Needs weight > 0.
  bool teacher = false;
};

// The frame loss on the dense tensor: seq2single's own decision, trained. A's score against
// a reference frame X is the mean over A's cells of the highest cosine to X's cells closer
// than depth_m (GT depth at the cell centre: the depth filter); A must score its pair's B
// above `negatives` other frames of B's view (same traverse, camera and condition) lying
// negative_min_m to negative_max_m from A, and above the batch's other B's at least
// negative_min_m away (InfoNCE at `temperature`, weighted by `weight`). The cell InfoNCE
// ranks single cells among thousands; what seq2single needs is that the right frame's
// nearest cells beat those of the frames around it, which is what this trains. weight 0 =
// off. Use with TrainFeaturesOptions::max_pair_distance_m below negative_min_m.
struct FrameLossOptions {
  double weight = 0;            // 0 = off.
  int negatives = 3;            // Frames of B's view per pair.
  double depth_m = 30;          // The depth filter on X's cells.
  double negative_min_m = 60;   // How far from A the negatives lie: at least ...
  double negative_max_m = 150;  // ... and at most (when drawn).
  double temperature = 0.02;    // InfoNCE temperature.
  // The negatives (this loss's, and the keypoint frame loss's near negatives) mined rather
  // than drawn: the `negatives` frames of B's view at least negative_min_m from A (no upper
  // bound) whose global descriptor, from the model's own head in the bank (as for the hard
  // negatives), is most similar to A's: the distant look-alikes that reach seq2single's top-N
  // candidates. false = drawn at random from negative_min_m to negative_max_m.
  bool negatives_mined = false;
};

// The keypoint losses on the dense tensor.
struct KeypointLossOptions {
  // Weight of the keypoint loss (KeypointLoss in keypoint_loss.h): over the cells a pair's
  // views share, each channel's softmax (values standardised per channel, at `temperature`)
  // must agree through the correspondences, so that the per-channel argmax keypoints
  // seq2single compares (paper III-A) fall on the same surface in both views; the
  // descriptor losses alone leave that to chance. 0 = off.
  double weight = 0;
  double temperature = 0.2;  // Of the softmax over the standardised channel values.
  // The softmax over every cell of each view (the other view's shared cells the target)
  // instead of over the shared cells only: seq2single's argmax runs over the whole image,
  // where a channel's peak may lie on what the other view never sees.
  bool whole_image = false;
  // Weight of the spread term (KeypointSpread in keypoint_loss.h) on both views of every
  // pair: keeps the channels' peaks on different cells. 0 = off.
  double spread_weight = 0;
  // Weight of seq2single's own frame comparison as a loss (KeypointFrameLoss in
  // keypoint_loss.h): the mean keypoint-descriptor cosine of a pair's two views must rank
  // above that of the batch's other pairs (standardised per row, at frame_temperature).
  // 0 = off.
  double frame_weight = 0;
  double frame_temperature = 0.5;  // Of the ranking.
  // The keypoint frame loss also ranks each A's B above FrameLossOptions::negatives frames of
  // B's own view lying negative_min_m to negative_max_m from A (sampled as for the frame
  // loss): the neighbours along the same traverse that seq2single's candidates are.
  bool frame_near_negatives = false;
};

struct TrainFeaturesOptions : TrainRunOptions {
  int pairs_per_step = 8;             // Frame pairs per batch (2 images each).
  int correspondences_per_pair = 64;  // Cells of A sampled per pair for the dense loss.
  int min_correspondences = 16;       // A pair needs at least this many correspondences.
  double max_pair_distance_m = 60;    // Camera centres of a pair at most this far apart.
  double min_place_separation_m = 50;   // Pairs of one batch from the same world this far apart.
  double opposing_fraction = 0.75;    // Share of pairs whose cameras look in opposite directions.
  // Pairs focused on conditions: a share focus_fraction of the batches draw A from views whose
  // traverse's condition is one of focus_a_conditions and B from views of the same world whose
  // condition is one of focus_b_conditions (B is the side the frame losses draw their near
  // negatives from, the reference's role). The other batches are drawn as before. 0 = off
  // (and then the sampling is exactly what it was without the option).
  double focus_fraction = 0;
  std::vector<std::string> focus_a_conditions, focus_b_conditions;
  double learning_rate = 1e-3;        // Adam, cosine decay to 1 % after 5 % warm-up.
  double temperature = 0.07;          // Dense InfoNCE temperature.
  // The dense InfoNCE leaves out of each sampled cell's negatives the cells of its target's
  // frame within this many cells of the target (row and column; experiments/dense_loss.h):
  // the next stretch of the same surface, often the same texture. 0 = every cell counts.
  int dense_exclude_radius = 0;
  double global_temperature = 0.1;    // Place InfoNCE temperature.
  double global_weight = 1.0;         // Weight of the place loss.
  // Weight of the absolute cosine loss on the dense tensor: corresponding cells toward
  // cosine 1, every other cell of the batch toward 0 (mean squared), because seq2single
  // compares keypoints by absolute cosine distance where InfoNCE only ranks. 0 = off.
  double absolute_weight = 0;
  // Weight of the half-mean place loss on the dense tensor: each image's half means (the mean
  // of each image half's L2-normalised cells, as the learned model's cell_half_mean_weight and
  // global_half_mean_weight use them) must rank the pair's B, in the pair's orientation,
  // above the batch's other B's and the frame negatives (InfoNCE at half_mean_temperature).
  // It trains the trunk and the dense head. 0 = off; not with mirror.
  double half_mean_weight = 0;
  double half_mean_temperature = 0.1;
  // Let the place loss train the trunk too (else it trains the global head only, on the
  // tensor the dense loss shapes: measured to be the stable choice, docs/learning.md).
  bool global_through_trunk = false;
  bool augment = true;                // Photometric augmentation.
  // With augment: also the saturation and tint jitter (false: brightness, contrast, gamma,
  // noise and blur only, so that the dense descriptors may keep the facades' colours).
  bool augment_colour = true;
  bool mirror = false;                // Mirror B left-right in half of the pairs.
  // Train only the global branch of an image_halves model (model.global_head): the trunk and
  // the dense head keep what --init-from gave them, the dense loss is not computed, and both
  // images of a pair are mirrored together in half of the pairs (the halves' relation stays).
  bool global_only = false;
  // Every bank_every steps the global descriptor of every training frame is computed with
  // the current branch (the bank), for the hard negatives and the mined frame negatives. A
  // resumed run recomputes the bank at its first step, so it continues exactly only when
  // resumed at a multiple of bank_every.
  int bank_every = 250;
  HardNegativeOptions hard_negatives;
  AttentionOptions attention;
  FrameLossOptions frame;
  KeypointLossOptions keypoint;
  int validate_every = 250;           // Steps between validation recalls (0 = only at the end).
  LearnedModelInfo model;             // Architecture; provenance is filled in here.
  void Check() const;
};

// The views one pair of a training batch was drawn from, as TrainFeatures draws them.
struct SampledPair {
  int dataset = 0;  // Index into TrainFeaturesOptions::datasets.
  std::string traverse_a, camera_a, traverse_b, camera_b;
  int frame_a = 0, frame_b = 0;
};
// The pairs of steps 0 .. steps - 1 that TrainFeatures(o) trains on, from the sampler alone
// (the frames are loaded, nothing is trained): to check what a focus draws before a long run,
// and for tests. InputError as TrainFeatures for bad options or datasets.
std::vector<SampledPair> SampleTrainingPairs(const TrainFeaturesOptions& o, long steps);

struct ValidationPoint {
  long step = 0;
  double recall_at_30m = 0;   // Global top-1 within 30 m of the query's position.
  double recall_at_60m = 0;   // ... within 60 m.
  double chance_at_60m = 0;   // Share of reference frames within 60 m, averaged over queries.
  int queries = 0;
};

using TrainSummary = TrainRunSummary<ValidationPoint>;

TrainSummary TrainFeatures(const TrainFeaturesOptions& options);

// The k frames j (indices into `score` and `centres`) with |centres[j] - a| >= min_distance_m
// that score highest, best first (ties: the lower index); fewer when fewer lie that far:
// one pair's mined negatives (TrainFeaturesOptions::hard_negatives, frame.negatives_mined).
std::vector<int> MostSimilarFramesBeyond(const std::vector<float>& score, const std::vector<Eigen::Vector3d>& centres,
                                         const Eigen::Vector3d& a, double min_distance_m, int k);

// Validation recall of a model on a dataset: the first traverse with a rear camera is the
// reference (rear), every other traverse of the same direction with a front camera a query
// (front): opposing viewpoints, as in the paper job.
ValidationPoint ValidateGlobal(const LearnedModel& model, const std::filesystem::path& dataset,
                               int threads);

}  // namespace janus::experiments
