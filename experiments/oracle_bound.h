// Oracle upper bounds for seq2single from ground-truth geometry (docs/learning.md, "What a
// perfect feature would reach"): how far better features could take the paper's matcher on a
// dataset, given its covisibility, its keypoints and its retrieval.
//
// The oracle code of a 3D world point X is a vector of random Fourier features,
// code_k(X) = cos(w_k . X + b_k) with w_k ~ N(0, I / sigma^2) and b_k ~ U(0, 2 pi), so that the
// cosine of two codes approximates the Gaussian kernel exp(-|X - Y|^2 / (2 sigma^2)): the
// same surface point gives the same code in every view and condition, points farther apart
// than a few sigma give unrelated codes. A frame's world point per grid cell comes from its GT
// depth (cell centre pixel), calibration and pose; cells without a return (or beyond
// max_depth_m) get the zero vector (cosine 0 with anything).
//
// Three tensors are compared, each through janus's own seq2single (ComputeDistances +
// EvaluateGrid, GT keypoint depths):
//   features            the model's own tensor (what janus matches with today)
//   features_keypoints  the model's per-channel keypoints with oracle descriptors: perfect
//                       descriptors at the keypoints the model picks
//   oracle              the whole tensor is the oracle code of each cell's world point: a
//                       perfectly view- and condition-invariant dense feature (its per-channel
//                       argmax keypoints land on the same surface in every view that sees it)
// and two candidate sets: the model's global top-N (the paper's pipeline) and every reference
// frame (no retrieval limit).
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "analysis/covisibility.h"
#include "core/dataset.h"
#include "matcher/dense_tensor.h"
#include "matcher/place_matcher.h"

namespace janus {

// The random Fourier code of world points.
struct OracleCode {
  std::vector<Eigen::Vector3d> frequency;  // w_k, 1 / metres.
  std::vector<double> phase;               // b_k, radians.
  int channels() const { return static_cast<int>(phase.size()); }
};

// A code of `channels` features of bandwidth sigma_m (deterministic for a seed).
OracleCode MakeOracleCode(int channels, double sigma_m, unsigned long long seed);

// The oracle tensor of one view on a rows x cols grid (the grid of the features compared
// with), sampled at each cell's centre pixel (floor((col + 0.5) * width / cols),
// floor((row + 0.5) * height / rows)), and optionally each cell's world point (NaN where the
// cell has no return within max_depth_m). InputError when the view's depth does not match
// its camera or holds a negative or non-finite value at a sampled pixel.
DenseTensor OracleTensor(const CovisibilityView& view, int rows, int cols, const OracleCode& code,
                         double max_depth_m, std::vector<Eigen::Vector3d>* cell_points = nullptr);

struct OracleBoundOptions {
  std::string model = "models/janus-features-v14.yaml";  // The learned model compared with.
  double sigma_m = 2;                 // Bandwidth of the oracle code.
  double max_depth_m = 80;            // Cells farther than this have no oracle code.
  int top_n = 5;                      // Candidates from the model's global head.
  double radius_m = 30;               // Recall radius (metres from the query's nearest reference frame).
  double repeat_radius_m = 2;         // Keypoints within this (3D) count as the same surface.
  double near_window_m = 60;          // "The place": reference frames within this of the query.
  double far_m = 150;                 // Reference frames farther than this are other places (> near_window_m).
  std::vector<double> depth_thresholds_m = {5, 10, 15, 20, 25, 30, 40, 60,
                                            std::numeric_limits<double>::infinity()};
  std::vector<int> seq_lens = {1, 2, 4, 6, 8, 10, 12, 16, 22};
  SequenceAnchor sequence_anchor = SequenceAnchor::kCentre;  // Where a candidate sits in its sequence.
  unsigned long long seed = 1;        // Seed of the oracle code.
  int threads = 0;                    // 0 = all cores; results do not depend on it.
  void Check() const;
};

// One grid cell of one (query, tensor, candidate set).
struct OracleBoundCell {
  std::string query;        // "<traverse>/<camera>"
  std::string tensor;       // "features", "features_keypoints" or "oracle"
  std::string candidates;   // "global_top_n" or "all"
  double depth_threshold_m = 0;
  int seq_len = 1;
  double recall = 0;        // seq2single recall at radius_m
};

// Per query traverse: what does not depend on the grid.
struct OracleBoundQuery {
  std::string query;
  int num_queries = 0;
  double chance = 0;                          // Chance recall at radius_m.
  double global_top1_recall = 0;              // The model's global top-1 at radius_m.
  double global_top_n_recall = 0;             // Some top-N candidate within radius_m.
  // Share of channels whose query and reference keypoints lie within repeat_radius_m of each
  // other in 3D, for the best reference frame within near_window_m of the query (mean over
  // queries), and for reference frames more than far_m away (the chance of that).
  double features_keypoint_repeatability = 0, features_keypoint_repeatability_far = 0;
  double oracle_keypoint_repeatability = 0, oracle_keypoint_repeatability_far = 0;
  // How well a tensor's keypoint descriptors tell the place from other places, before any
  // depth filter, sequence or retrieval: s(q, r) = the mean over channels k of the cosine of
  // the descriptors at channel k's keypoint in query q and in reference frame r (seq2single's
  // per-keypoint comparison, l = 1, every keypoint). Per query, the covisible frame is the
  // reference frame within near_window_m whose keypoints land on the query's surfaces most often
  // (GT, as for repeatability; the first such frame on ties); the far frames lie more than far_m
  // away.
  struct Separation {
    double covisible = 0;         // Mean over queries of s(q, covisible frame).
    double far = 0;               // Mean over queries of the mean s over far frames.
    double far_sd = 0;            // Mean over queries of the standard deviation of s over far frames.
    double far_above_share = 0;   // Mean over queries of the share of far frames with s >= s(q, covisible).
  };
  Separation features_separation, features_keypoints_separation, oracle_separation;
};

struct OracleBoundResult {
  std::string reference;  // "<traverse>/<camera>"
  std::vector<OracleBoundQuery> queries;
  std::vector<OracleBoundCell> cells;
};

struct TraverseCamera {
  std::string traverse;
  std::string camera;
};

// Runs the study (progress on stderr). Needs depth, poses and calibration for every view;
// InputError otherwise.
OracleBoundResult RunOracleBound(const Dataset& dataset, const TraverseCamera& reference,
                                 const std::vector<TraverseCamera>& queries,
                                 const OracleBoundOptions& options);

// cells.csv (query, tensor, candidates, depth_threshold_m, seq_len,
// seq2single_recall_at_<r>m, chance_recall_at_<r>m) and queries.csv (one row per query
// traverse with the fields of OracleBoundQuery), each written atomically into `folder`.
void WriteOracleBound(const std::filesystem::path& folder, const OracleBoundResult& result,
                      const OracleBoundOptions& options);

// A short text table: per query and tensor, the best cell for each candidate set.
std::string OracleBoundSummary(const OracleBoundResult& result, const OracleBoundOptions& options);

}  // namespace janus
