// janus train features: learns the dense tensor and global head of the `learned` feature
// backend from rendered training datasets (docs/learning.md).
// janus train depth: learns the monocular depth network of the `learned` depth source
// (docs/depth_and_baselines.md).
//
//   janus train features DATASET... -o models/janus-features-v1.yaml [--validation DIR]
//                        [--steps N] [--max-minutes M] [--resume] [--seed S] ...
//   janus train depth DATASET... -o models/janus-depth-v2.yaml [--validation DIR]
//                     [--steps N] [--max-minutes M] [--resume] [--seed S] ...
//   janus train whitening DATASET... --model M.yaml -o OUT.yaml [--reference t0/rear]
//                         [--query t1/front ...] [--radius 30] [--shrinkage 0.9] [--dims 256] ...
//   janus train vlad DATASET... --model M.yaml -o OUT.yaml [--camera t0/rear ...] [--clusters 16]
//                    [--temperature 30] [--scale 0.1] [--dark-scale 0.5] [--samples 128000] ...
//   janus train gate DATASET... --model M.yaml -o OUT.yaml [--condition dawn_winter] [--radius 60] ...
//   janus train vlad-projection DATASET... --model M.yaml -o OUT.yaml [--dims 64] [--weight 0.05] ...
#include <cstdio>
#include <sstream>

#include "apps/command_line.h"
#include "apps/commands.h"
#include "core/safe_path.h"
#include "core/version.h"
#include "experiments/train_depth.h"
#include "experiments/train_features.h"
#include "experiments/train_gate.h"
#include "experiments/train_vlad.h"
#include "experiments/train_whitening.h"

namespace janus::apps {
namespace {

// The options both `janus train` commands take first, in this order: the datasets, -o,
// --validation, --checkpoint-dir, --resume, --init-from, --steps, --max-minutes.
template <class Options>
void AddTrainHeadOptions(CLI::App* cmd, Options* o, std::vector<std::string>* datasets,
                         const std::string& datasets_help, const std::string& validation_help) {
  cmd->add_option("datasets", *datasets, datasets_help)->required();
  cmd->add_option("-o,--output", o->output, "Model YAML to write; the weights (.pt) go beside it")
      ->required();
  cmd->add_option("--validation", o->validation, validation_help);
  cmd->add_option("--checkpoint-dir", o->checkpoint_dir, "Checkpoint folder (default <output>.ckpt)");
  cmd->add_flag("--resume", o->resume, "Continue from the checkpoint");
  cmd->add_option("--init-from", o->init_from,
                  "Start from this model's parameters where names and shapes agree (repeatable: a later model "
                  "over an earlier one)")
      ->allow_extra_args(false);
  cmd->add_flag("--init-average", o->init_average,
                "Start from the mean of the --init-from models' tensors (each over the models that have it with "
                "that name and shape: a model soup of runs from one starting point) instead of a later one over "
                "an earlier one");
  cmd->add_option("--steps", o->steps, "Optimiser steps in all (default 3000)");
  cmd->add_option("--max-minutes", o->max_minutes, "Stop with a checkpoint and a model after this wall time");
}

// The options both take last: --world, --threads, --seed.
template <class Options>
void AddTrainTailOptions(CLI::App* cmd, Options* o, std::vector<std::string>* worlds) {
  cmd->add_option("--world", *worlds, "World YAMLs the datasets were generated from (recorded in the model)");
  cmd->add_option("--threads", o->threads, "libtorch threads (0 = all cores)");
  cmd->add_option("--seed", o->seed, "Seed (default 1)");
}

// What a model file records of the run that makes it: the worlds, the janus version and the
// command line exactly as typed (every option, defaults left out as the user left them out).
void RecordRun(ModelProvenance* p, const std::vector<std::string>& worlds) {
  p->training_worlds = worlds;
  p->janus_version = std::string(kVersion) + " (commit " + kGitCommit + ")";
  p->command = InvokedCommandLine();
}

// The start of a run's callback: checks -o and --checkpoint-dir, fills the datasets and the
// run's record (RecordRun) into `o`.
template <class Options>
void StartTrainRun(Options* o, const std::vector<std::string>& datasets, const std::vector<std::string>& worlds,
                   const std::string& command) {
  CheckOutputFile(o->output, command + " --output", "model YAML");
  if (!o->checkpoint_dir.empty())
    CheckOutputFolder(o->checkpoint_dir, command + " --checkpoint-dir", "checkpoint folder",
                      /*from_file=*/false);
  for (const auto& d : datasets) o->datasets.emplace_back(d);
  RecordRun(&o->model, worlds);
}

void RegisterTrainDepth(CLI::App* train) {
  auto o = std::make_shared<experiments::TrainDepthOptions>();
  auto worlds = std::make_shared<std::vector<std::string>>();
  auto datasets = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = train->add_subcommand(
      "depth", "Train the monocular depth network of the `learned` depth source on rendered datasets");
  AddTrainHeadOptions(cmd, o.get(), datasets.get(),
                      "Training datasets with gt depth (janus generate of scenes/train/*.yaml)",
                      "Held-out training-side dataset for validation (never an evaluation world)");
  cmd->add_option("--batch", o->batch, "Images per step (default 8)");
  cmd->add_option("--lr", o->learning_rate, "Adam learning rate (default 1e-3)");
  cmd->add_option("--si-lambda", o->si_lambda, "Lambda of the scale-invariant log loss (default 0.5)");
  cmd->add_option("--smoothness", o->smoothness_weight, "Weight of the edge-aware smoothness (default 1e-3)");
  cmd->add_option("--far-weight", o->far_weight, "Weight of the far hinge on sky / beyond-max pixels (default 0.1)");
  cmd->add_flag("!--no-augment", o->augment, "No photometric augmentation");
  cmd->add_flag("!--no-flip", o->flip, "No left-right mirroring");
  cmd->add_option("--validate-every", o->validate_every, "Steps between validations (default 500)");
  cmd->add_option("--validation-frames", o->validation_frames, "Validation frames, evenly spaced (default 200)");
  cmd->add_option("--checkpoint-every", o->checkpoint_every, "Steps between checkpoints (default 100)");
  cmd->add_option("--input-width", o->model.input_width, "Network input width (default 160)");
  cmd->add_option("--input-height", o->model.input_height, "Network input height (default 120)");
  cmd->add_option("--max-depth", o->model.max_depth_m, "Largest depth the network predicts, metres (default 80)");
  AddTrainTailOptions(cmd, o.get(), worlds.get());
  cmd->callback([o, worlds, datasets] {
    StartTrainRun(o.get(), *datasets, *worlds, "janus train depth");
    const auto s = experiments::TrainDepth(*o);
    std::printf("train depth: %s after step %ld (%s), %.1f s; loss %.4f -> %.4f\n", s.model.string().c_str(),
                s.steps, s.interrupted ? "stopped early" : "done", s.seconds, s.first_loss, s.last_loss);
    for (const auto& v : s.validation)
      std::printf("  step %6ld: median-scaled abs_rel %.4f delta1 %.4f (day %.4f / %.4f, night %.4f / %.4f), "
                  "metric abs_rel %.4f, %d frames\n",
                  v.step, v.abs_rel, v.delta1, v.abs_rel_day, v.delta1_day, v.abs_rel_night, v.delta1_night,
                  v.abs_rel_metric, v.frames);
  });
}

void RegisterTrainFeatures(CLI::App* train) {
  auto o = std::make_shared<experiments::TrainFeaturesOptions>();
  auto worlds = std::make_shared<std::vector<std::string>>();
  auto datasets = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = train->add_subcommand(
      "features", "Train the learned feature tensor and global head on rendered datasets");
  AddTrainHeadOptions(cmd, o.get(), datasets.get(), "Training datasets (janus generate of scenes/train/*.yaml)",
                      "Held-out training-side dataset for the validation recall (never an evaluation world)");
  cmd->add_option("--pairs", o->pairs_per_step, "Frame pairs per step (default 8)");
  cmd->add_option("--correspondences", o->correspondences_per_pair, "Cells sampled per pair (default 64)");
  cmd->add_option("--min-correspondences", o->min_correspondences,
                  "A pair needs at least this many cell correspondences (default 16)");
  cmd->add_option("--lr", o->learning_rate, "Adam learning rate (default 1e-3)");
  cmd->add_option("--dense-exclude-radius", o->dense_exclude_radius,
                  "Dense InfoNCE: cells within this many cells of a target in its own frame are not its "
                  "negatives (default 0 = all count)");
  cmd->add_option("--opposing-fraction", o->opposing_fraction, "Share of opposing-view pairs (default 0.5)");
  cmd->add_option("--focus-fraction", o->focus_fraction,
                  "Share of batches whose A comes from a traverse with one of --focus-a-conditions and B from one "
                  "with --focus-b-conditions (B: the reference's side, where the frame losses' near negatives come "
                  "from; default 0 = off)");
  cmd->add_option("--focus-a-conditions", o->focus_a_conditions,
                  "Conditions of A in focused batches (the queries' side, e.g. dawn_winter night_autumn)");
  cmd->add_option("--focus-b-conditions", o->focus_b_conditions,
                  "Conditions of B in focused batches (the reference's side, e.g. overcast_autumn)");
  cmd->add_option("--global-weight", o->global_weight, "Weight of the place loss (default 1)");
  cmd->add_option("--absolute-weight", o->absolute_weight,
                  "Weight of the absolute cosine loss: corresponding cells toward cosine 1, other "
                  "cells toward 0 (default 0 = off)");
  cmd->add_option("--half-mean-place-weight", o->half_mean_weight,
                  "Weight of the half-mean place loss on the dense tensor: the means of each image half's cells "
                  "(what --cell-half-mean-weight and --global-half-mean-weight use) must rank the pair's B above "
                  "the batch's other B's and the frame negatives (default 0 = off; not with --mirror)");
  cmd->add_option("--half-mean-temperature", o->half_mean_temperature, "Half-mean place loss: InfoNCE temperature (default 0.1)");
  cmd->add_flag("!--no-augment", o->augment, "No photometric augmentation");
  cmd->add_flag("!--no-colour-augment", o->augment_colour,
                "Photometric augmentation without its saturation and tint jitter (brightness, contrast, gamma, "
                "noise and blur stay)");
  cmd->add_flag("--global-through-trunk", o->global_through_trunk,
                "The place loss trains the trunk too (default: the global head only)");
  cmd->add_flag("--mirror", o->mirror, "Mirror B left-right in half of the pairs");
  cmd->add_option("--global-head", o->model.global_head,
                  "Global descriptor: tensor_mean (from the dense tensor), image_halves (own branch on the image, "
                  "left and right halves) or facade_colour (own branch predicts where the near facades are; "
                  "hue-saturation histograms of them per half, --global-dims 128; default tensor_mean)");
  cmd->add_option("--global-dims", o->model.global_dims, "Global descriptor length (default 256)");
  cmd->add_option("--global-tensor-weight", o->model.global_tensor_weight,
                  "facade_colour: share of the similarity from a tensor_mean head of the same model (its "
                  "dimensions follow the 128 colour bins in --global-dims; default 0 = colours only)");
  cmd->add_option("--colour-min-luminance", o->model.colour_min_luminance,
                  "facade_colour with --global-tensor-weight: images darker than this mean luminance (0-1) have no "
                  "colour part, the tensor head ranks them alone (written to the model YAML; default 0 = off)");
  cmd->add_option("--colour-balance", o->model.colour_balance,
                  "facade_colour: none (default) or grey_world (each channel scaled so that the image's mean "
                  "is grey before hue and saturation are binned; written to the model YAML)");
  cmd->add_option("--descriptor-pooling", o->model.descriptor_pooling,
                  "image_halves, facade_colour: the matcher's tensor is the mean of each cell's k x k neighbourhood "
                  "(odd k; training sees the network's own cells; written to the model YAML; default 1 = off)");
  cmd->add_option("--cell-context-weight", o->model.cell_context_weight,
                  "facade_colour: extend each cell's descriptor by the colours of its image half, weighted w in the "
                  "cosine (written to the model YAML; an inference-time key; default 0 = off)");
  cmd->add_option("--cell-half-mean-weight", o->model.cell_half_mean_weight,
                  "extend each cell's descriptor by the mean of its image half's cells, weighted v in the cosine "
                  "(written to the model YAML; an inference-time key; default 0 = off)");
  cmd->add_option("--global-half-mean-weight", o->model.global_half_mean_weight,
                  "facade_colour: append the means of the image halves' cells to the global descriptor, weighted h in "
                  "the cosine; a dark image is described by them alone (written to the model YAML; an inference-time "
                  "key; default 0 = off)");
  cmd->add_option("--global-cell-norm", o->model.global_cell_norm,
                  "image_halves: centre each cell's descriptor by the image's own statistics (instance) or by the "
                  "training batches' running mean (running_mean; default instance)");
  cmd->add_flag("--global-only", o->global_only,
                "Train only the global branch (image_halves, facade_colour; use with --init-from a trained model)");
  cmd->add_option("--hard-negatives", o->hard_negatives.count,
                  "Hard negatives per pair for the place loss, mined from a bank of every training frame's "
                  "global descriptor (image_halves, facade_colour; default 0 = the batch's other pairs only)");
  cmd->add_option("--bank-every", o->bank_every, "Steps between recomputations of the descriptor bank (default 250)");
  cmd->add_option("--hard-negative-distance", o->hard_negatives.distance_m,
                  "Hard negatives lie at least this far from A, in metres (default 100)");
  cmd->add_option("--attention-weight", o->attention.weight,
                  "image_halves, facade_colour: weight of the loss that teaches the branch's pooling weights to look at "
                  "buildings closer than --attention-depth (GT labels and depth; default 0 = off)");
  cmd->add_option("--attention-depth", o->attention.depth_m,
                  "Buildings closer than this, in metres, are where the branch should look (default 30)");
  cmd->add_flag("--attention-teacher", o->attention.teacher,
                "With --attention-weight: pool with the GT attention in training (the learned weights, "
                "trained towards it, are used at inference)");
  cmd->add_option("--max-pair-distance", o->max_pair_distance_m,
                  "A pair's camera centres lie at most this far apart, in metres (default 60)");
  cmd->add_option("--frame-weight", o->frame.weight,
                  "Weight of the frame loss on the dense tensor: A's mean best cosine to its B's cells closer than "
                  "--frame-depth must beat that to frames of B's view --frame-negative-min to --frame-negative-max "
                  "from A (seq2single's decision; default 0 = off)");
  cmd->add_option("--frame-negatives", o->frame.negatives, "Frame loss: negatives per pair from B's view (default 3)");
  cmd->add_option("--frame-depth", o->frame.depth_m,
                  "Frame loss: reference cells closer than this, in metres, are matched (default 30)");
  cmd->add_option("--frame-negative-min", o->frame.negative_min_m,
                  "Frame loss: negatives lie at least this far from A, in metres (default 60)");
  cmd->add_option("--frame-negative-max", o->frame.negative_max_m,
                  "Frame loss: negatives lie at most this far from A, in metres (default 150)");
  cmd->add_option("--frame-temperature", o->frame.temperature, "Frame loss: InfoNCE temperature (default 0.02)");
  cmd->add_option("--keypoint-weight", o->keypoint.weight,
                  "Weight of the keypoint loss on the dense tensor: each channel's softmax over the cells a pair "
                  "shares must agree through the correspondences, so per-channel argmax keypoints land on the same "
                  "surface (default 0 = off)");
  cmd->add_option("--keypoint-temperature", o->keypoint.temperature,
                  "Keypoint loss: softmax temperature of the per-channel standardised values (default 0.2)");
  cmd->add_flag("--keypoint-whole-image", o->keypoint.whole_image,
                "Keypoint loss: softmax over every cell of each view, the other view's shared cells the target "
                "(pulls each channel's whole-image peak onto what both views show)");
  cmd->add_option("--keypoint-spread", o->keypoint.spread_weight,
                  "With --keypoint-weight: weight of a term keeping the channels' peaks on different cells "
                  "(log of cells x the squared channel-mean softmax; default 0 = off)");
  cmd->add_option("--keypoint-frame-weight", o->keypoint.frame_weight,
                  "Weight of seq2single's own frame comparison as a loss: the mean cosine of the descriptors at "
                  "each channel's argmax keypoint must rank a pair's two views above the batch's other pairs "
                  "(default 0 = off)");
  cmd->add_option("--keypoint-frame-temperature", o->keypoint.frame_temperature,
                  "Temperature of that ranking, on scores standardised over each row's candidates (default 0.5)");
  cmd->add_flag("--keypoint-frame-near-negatives", o->keypoint.frame_near_negatives,
                "Keypoint frame loss: also rank each pair above --frame-negatives frames of B's own view "
                "--frame-negative-min to --frame-negative-max metres from A (the neighbours seq2single must beat)");
  cmd->add_flag("--frame-negatives-mined", o->frame.negatives_mined,
                "Frame loss, keypoint frame loss near negatives: mine the --frame-negatives frames of B's view "
                "at least --frame-negative-min from A that the model's global head (the bank, every "
                "--bank-every steps) ranks closest to A, instead of drawing them up to --frame-negative-max");
  cmd->add_option("--validate-every", o->validate_every, "Steps between validations (default 250)");
  cmd->add_option("--checkpoint-every", o->checkpoint_every, "Steps between checkpoints (default 100)");
  cmd->add_option("--channels", o->model.channels, "Tensor channels C (default 256)");
  cmd->add_option("--widths", o->model.widths,
                  "Channels of the trunk's four stride-2 stages (default 16 32 96 192; --init-from copies "
                  "only the tensors whose shapes agree)")
      ->expected(4);
  cmd->add_option("--input-width", o->model.input_width, "Network input width (default 320)");
  cmd->add_option("--input-height", o->model.input_height, "Network input height (default 240)");
  AddTrainTailOptions(cmd, o.get(), worlds.get());
  cmd->callback([o, worlds, datasets] {
    StartTrainRun(o.get(), *datasets, *worlds, "janus train features");
    const auto s = experiments::TrainFeatures(*o);
    std::printf("train features: %s after step %ld (%s), %.1f s; loss %.4f -> %.4f\n",
                s.model.string().c_str(), s.steps, s.interrupted ? "stopped early" : "done", s.seconds,
                s.first_loss, s.last_loss);
    for (const auto& v : s.validation)
      std::printf("  step %6ld: global top-1 within 30 m %.3f, within 60 m %.3f (chance %.3f), %d queries\n",
                  v.step, v.recall_at_30m, v.recall_at_60m, v.chance_at_60m, v.queries);
  });
}

void RegisterTrainWhitening(CLI::App* train) {
  auto o = std::make_shared<experiments::TrainWhiteningOptions>();
  auto worlds = std::make_shared<std::vector<std::string>>();
  auto datasets = std::make_shared<std::vector<std::string>>();
  auto model = std::make_shared<std::string>();
  CLI::App* cmd = train->add_subcommand(
      "whitening",
      "Fit a learned whitening of a learned model's global descriptor on cross-view positives of rendered "
      "worlds the network never trained on (docs/learning.md)");
  cmd->add_option("datasets", *datasets, "Datasets of fitting worlds (janus generate of scenes/train/fit_*.yaml)")
      ->required();
  cmd->add_option("--model", *model, "The learned model whose global descriptor is whitened")->required();
  cmd->add_option("-o,--output", o->output,
                  "Model YAML to write: the model's keys and the whitening (OUT.whitening.bin beside it); the "
                  "weights are copied beside it when they lie elsewhere")
      ->required();
  cmd->add_option("--reference", o->reference, "The reference traverse/camera of every dataset (default t0/rear)");
  cmd->add_option("--query", o->queries,
                  "A query traverse/camera (repeatable; default every other traverse's front camera)");
  cmd->add_option("--radius", o->fit.radius_m, "A query and a reference within this many metres are positives (default 30)");
  cmd->add_option("--shrinkage", o->fit.shrinkage,
                  "Shrinkage of the positives' covariance towards its mean eigenvalue, (0, 1] (default 0.9)");
  cmd->add_option("--dims", o->fit.dims, "Dimensions of the whitened part (default 256)");
  cmd->add_option("--weight", o->weight,
                  "The whitened part's share of the descriptor's similarity, (0, 1) (default 0.85; dark images keep "
                  "the descriptor alone)");
  cmd->add_option("--validation", o->validation,
                  "A validation dataset (never an evaluation world): its global top-1, rear reference against front "
                  "queries, before and after the whitening");
  cmd->add_option("--world", *worlds, "World YAMLs the datasets were generated from (recorded in the model)");
  cmd->add_option("--threads", o->threads, "Worker threads (0 = all cores)");
  cmd->callback([o, worlds, datasets, model] {
    CheckOutputFile(o->output, "janus train whitening --output", "model YAML");
    o->model = *model;
    for (const auto& d : *datasets) o->datasets.emplace_back(d);
    RecordRun(&o->provenance, *worlds);
    const auto s = experiments::TrainWhitening(*o);
    std::printf("train whitening: %s from %d sets, %ld descriptors, %ld positive pairs, %.1f s\n",
                s.model.string().c_str(), s.sets, s.descriptors, s.positives, s.seconds);
    if (!o->validation.empty())
      for (const auto& [name, v] : {std::pair{"before", s.before}, std::pair{"after", s.after}})
        std::printf("  %-6s: global top-1 within 30 m %.3f, within 60 m %.3f (chance %.3f), %d queries\n", name,
                    v.recall_at_30m, v.recall_at_60m, v.chance_at_60m, v.queries);
  });
}

void RegisterTrainVlad(CLI::App* train) {
  auto o = std::make_shared<experiments::TrainVladOptions>();
  auto worlds = std::make_shared<std::vector<std::string>>();
  auto datasets = std::make_shared<std::vector<std::string>>();
  auto cameras = std::make_shared<std::vector<std::string>>();
  auto model = std::make_shared<std::string>();
  CLI::App* cmd = train->add_subcommand(
      "vlad",
      "Fit the centres of a cell VLAD of a learned model's image halves (a spherical k-means of its cells) on "
      "rendered worlds the network never trained on; dark images rank with it (docs/learning.md)");
  cmd->add_option("datasets", *datasets, "Datasets of fitting worlds (janus generate of scenes/train/fit_*.yaml)")
      ->required();
  cmd->add_option("--model", *model, "The learned model (a facade_colour one, as the committed models)")->required();
  cmd->add_option("-o,--output", o->output,
                  "Model YAML to write: the model's keys and the cell VLAD (OUT.vlad.bin beside it); the weights "
                  "are copied beside it when they lie elsewhere")
      ->required();
  cmd->add_option("--camera", *cameras, "A traverse/camera whose frames' cells are sampled (repeatable; default t0/rear)");
  cmd->add_option("--clusters", o->kmeans.clusters, "Centres K (default 16)");
  cmd->add_option("--iterations", o->kmeans.iterations, "k-means rounds (default 30)");
  cmd->add_option("--restarts", o->kmeans.restarts, "k-means starts; the best is kept (default 3)");
  cmd->add_option("--seed", o->kmeans.seed, "Seed of the sample and the starts (default 1)");
  cmd->add_option("--samples", o->samples, "Cells sampled in all, the same number from every frame (default 128000)");
  cmd->add_option("--temperature", o->temperature, "Soft assignment: softmax of this times the cosine (default 30)");
  cmd->add_option("--scale", o->scale, "The VLAD part's scale for a bright image (default 0.1)");
  cmd->add_option("--dark-scale", o->dark_scale,
                  "... for an image darker than the model's colour_min_luminance (default 0.5)");
  cmd->add_option("--validation", o->validation,
                  "A validation dataset (never an evaluation world): its global top-1, rear reference against front "
                  "queries, before and after");
  cmd->add_option("--world", *worlds, "World YAMLs the datasets were generated from (recorded in the model)");
  cmd->add_option("--threads", o->threads, "Worker threads (0 = all cores)");
  cmd->callback([o, worlds, datasets, cameras, model] {
    CheckOutputFile(o->output, "janus train vlad --output", "model YAML");
    o->model = *model;
    for (const auto& d : *datasets) o->datasets.emplace_back(d);
    if (!cameras->empty()) o->cameras = *cameras;
    RecordRun(&o->provenance, *worlds);
    const auto s = experiments::TrainVlad(*o);
    std::printf("train vlad: %s from %ld cells of %ld frames, mean cosine to the nearest centre %.4f, %.1f s\n",
                s.model.string().c_str(), s.cells, s.frames, s.mean_cosine, s.seconds);
    if (!o->validation.empty())
      for (const auto& [name, v] : {std::pair{"before", s.before}, std::pair{"after", s.after}})
        std::printf("  %-6s: global top-1 within 30 m %.3f, within 60 m %.3f (chance %.3f), %d queries\n", name,
                    v.recall_at_30m, v.recall_at_60m, v.chance_at_60m, v.queries);
  });
}

void RegisterTrainVladProjection(CLI::App* train) {
  auto o = std::make_shared<experiments::TrainVladProjectionOptions>();
  auto worlds = std::make_shared<std::vector<std::string>>();
  auto datasets = std::make_shared<std::vector<std::string>>();
  auto cameras = std::make_shared<std::vector<std::string>>();
  auto model = std::make_shared<std::string>();
  CLI::App* cmd = train->add_subcommand(
      "vlad-projection",
      "Fit the principal axes of a learned model's half VLADs on rendered worlds the network never trained on; "
      "every cell then carries its half's projected VLAD as context for seq2single (docs/learning.md)");
  cmd->add_option("datasets", *datasets, "Datasets of fitting worlds (janus generate of scenes/train/fit_*.yaml)")
      ->required();
  cmd->add_option("--model", *model, "The learned model (with a cell VLAD, as models/janus-features-v13)")->required();
  cmd->add_option("-o,--output", o->output,
                  "Model YAML to write: the model's keys and the VLAD context (OUT.vladproj.bin beside it); the "
                  "weights and centres are copied beside it when they lie elsewhere")
      ->required();
  cmd->add_option("--camera", *cameras,
                  "A traverse/camera whose frames are used (repeatable; default t0/rear t1/front t2/front t3/front)");
  cmd->add_option("--dims", o->dims, "Principal axes kept, cell_vlad_projection_dims (default 64)");
  cmd->add_option("--weight", o->weight, "cell_vlad_context_weight, 0 < u <= 1 (default 0.05)");
  cmd->add_option("--samples", o->samples, "Half VLADs used at most, 2 a frame, every k-th frame (default 2048)");
  cmd->add_option("--world", *worlds, "World YAMLs the datasets were generated from (recorded in the model)");
  cmd->add_option("--threads", o->threads, "Worker threads (0 = all cores)");
  cmd->callback([o, worlds, datasets, cameras, model] {
    CheckOutputFile(o->output, "janus train vlad-projection --output", "model YAML");
    o->model = *model;
    for (const auto& d : *datasets) o->datasets.emplace_back(d);
    if (!cameras->empty()) o->cameras = *cameras;
    RecordRun(&o->provenance, *worlds);
    const auto s = experiments::TrainVladProjection(*o);
    std::printf("train vlad-projection: %s from %ld half VLADs of %ld frames, %d axes keep %.4f of their variance, "
                "%.1f s\n",
                s.model.string().c_str(), s.halves, s.frames, o->dims, s.explained, s.seconds);
  });
}

void RegisterTrainGate(CLI::App* train) {
  auto o = std::make_shared<experiments::TrainGateOptions>();
  auto worlds = std::make_shared<std::vector<std::string>>();
  auto datasets = std::make_shared<std::vector<std::string>>();
  auto model = std::make_shared<std::string>();
  CLI::App* cmd = train->add_subcommand(
      "gate",
      "Fit a condition gate of a learned model (a logistic regression on an image's colour statistics) and the "
      "weights of its global descriptor's blocks for the images it fires on, on rendered worlds the network never "
      "trained on (docs/learning.md)");
  cmd->add_option("datasets", *datasets, "Datasets of fitting worlds (janus generate of scenes/train/fit_*.yaml)")
      ->required();
  cmd->add_option("--model", *model, "The learned model (with a cell VLAD, as models/janus-features-v12)")->required();
  cmd->add_option("-o,--output", o->output,
                  "Model YAML to write: the model's keys and the gate; the weights and centres are copied beside it "
                  "when they lie elsewhere")
      ->required();
  cmd->add_option("--reference", o->reference, "The reference traverse/camera of every dataset (default t0/rear)");
  cmd->add_option("--condition", o->condition, "The traverse condition the gate detects (default dawn_winter)");
  cmd->add_option("--radius", o->radius_m, "References within this many metres of a query are its places (default 60)");
  cmd->add_option("--iterations", o->iterations, "Adam steps of the block weights (default 100)");
  cmd->add_option("--lr", o->learning_rate, "Their learning rate (default 0.05)");
  cmd->add_option("--world", *worlds, "World YAMLs the datasets were generated from (recorded in the model)");
  cmd->add_option("--threads", o->threads, "Worker threads (0 = all cores)");
  cmd->callback([o, worlds, datasets, model] {
    CheckOutputFile(o->output, "janus train gate --output", "model YAML");
    o->model = *model;
    for (const auto& d : *datasets) o->datasets.emplace_back(d);
    RecordRun(&o->provenance, *worlds);
    const auto s = experiments::TrainGate(*o);
    std::printf("train gate: %s; gate fitted on %ld images (%ld of the condition), accuracy %.4f; block weights on %ld "
                "queries, InfoNCE %.4f -> %.4f; %.1f s\n",
                s.model.string().c_str(), s.images, s.condition_images, s.gate_accuracy, s.queries, s.first_loss,
                s.last_loss, s.seconds);
  });
}

}  // namespace

void RegisterTrain(CLI::App* app) {
  CLI::App* train = app->add_subcommand("train", "Train networks in simulation (learned features, monocular depth, a global whitening, a cell VLAD, a condition gate, a VLAD projection)");
  RegisterTrainDepth(train);
  RegisterTrainFeatures(train);
  RegisterTrainWhitening(train);
  RegisterTrainVlad(train);
  RegisterTrainGate(train);
  RegisterTrainVladProjection(train);
  train->require_subcommand(1);
}

}  // namespace janus::apps
