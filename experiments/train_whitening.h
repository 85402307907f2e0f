// janus train whitening: a learned whitening of a model's global descriptor (Radenovic et al.,
// "Fine-tuning CNN image retrieval with no human annotation", TPAMI 2019, section 3.4),
// fitted on cross-view positives of rendered worlds the network never trained on
// (docs/learning.md).
//
// For descriptor sets (a reference traverse and a query traverse of one world each, the
// queries' halves exchanged where the cameras look opposite ways):
//  - m is the mean of every descriptor;
//  - the positives are every (query, reference) pair whose positions lie within radius_m; the
//    covariance of their differences, C = sum (q - r)(q - r)^T / n, is shrunk towards its mean
//    eigenvalue, C' = (1 - s) C + s tr(C) / D I, so that directions no positive pair varies in
//    are not blown up;
//  - W = C'^(-1/2) whitens what varies between two views of a place;
//  - the centred descriptors' covariance after W is diagonalised and its `dims` largest
//    directions kept (PCA): P = V^T W.
// unit(P (g - m)) then ranks places by what tells them apart beyond what a change of view and
// condition does to a descriptor. Everything is computed in double, deterministically (Eigen's
// symmetric eigensolver, one thread), and each row of P is given the sign that makes its
// largest entry positive.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "experiments/train_features.h"
#include "matcher/torch_model.h"

namespace janus::experiments {

struct WhiteningFitOptions {
  double radius_m = 30;    // A query and a reference within this are a positive pair.
  double shrinkage = 0.9;  // s, in (0, 1].
  int dims = 256;          // Rows of P, at most the descriptor's length.
  void Check() const;
};

// One reference traverse and one query traverse: descriptors as rows, positions in the plane.
struct WhiteningSet {
  Eigen::MatrixXd reference, query;
  std::vector<Eigen::Vector2d> reference_xy, query_xy;
  std::string name;  // For messages: "dataset: query vs reference".
};

struct Whitening {
  Eigen::VectorXd mean;        // m (D).
  Eigen::MatrixXd projection;  // P (dims x D).
  long positives = 0;          // Positive pairs the covariance was estimated from.
};

// InputError when the sets disagree in length, hold no descriptor or no positive pair, or
// `dims` exceeds the descriptor's length.
Whitening FitWhitening(const std::vector<WhiteningSet>& sets, const WhiteningFitOptions& options);

// "traverse/camera" -> {traverse, camera}; InputError naming `option` (the command and its
// flag) otherwise.
std::pair<std::string, std::string> TraverseCamera(const std::string& s, const std::string& option);

// unit(P (g - m)) for each row of `g`.
Eigen::MatrixXd ApplyWhitening(const Whitening& w, const Eigen::MatrixXd& g);

struct TrainWhiteningOptions {
  std::filesystem::path model;   // The model whose global descriptor is whitened.
  std::filesystem::path output;  // The model YAML written: the same network and keys plus the whitening.
  std::vector<std::filesystem::path> datasets;
  std::string reference = "t0/rear";  // traverse/camera, in every dataset.
  // traverse/camera of the queries; empty = every other traverse's front camera.
  std::vector<std::string> queries;
  WhiteningFitOptions fit;
  double weight = 0.85;  // global_whitening_weight: the whitened part's share of the similarity.
  // A validation dataset ("" = none): the global top-1 of its rear reference against its front
  // queries (as `janus train features --validation`), with the model before and after.
  std::filesystem::path validation;
  int threads = 0;       // 0 = all cores.
  ModelProvenance provenance;  // command, worlds, janus_version; the rest is filled in.
  void Check() const;
};

struct TrainWhiteningSummary {
  std::filesystem::path model;
  int sets = 0;
  long descriptors = 0;
  long positives = 0;
  double seconds = 0;
  ValidationPoint before, after;  // With a validation dataset.
};

// Computes the model's retrieval descriptors of every set (progress on stderr), fits the
// whitening and writes the model (the weights copied beside `output` when they lie elsewhere).
TrainWhiteningSummary TrainWhitening(const TrainWhiteningOptions& options);

}  // namespace janus::experiments
