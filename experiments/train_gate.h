// janus train gate: a condition gate for a learned model's global descriptor
// (LearnedModelInfo::gate_condition), fitted on rendered worlds the network never trained on
// (docs/learning.md).
//
// Two fits, both deterministic (double, a fixed order, full-batch):
//  - the gate: a logistic regression of "this image shows the condition" on
//    ImageConditionFeatures, standardised, by gradient descent with a small L2 penalty, on every
//    image of the given datasets' reference and query cameras (the condition is each
//    traverse's own, from traverse.yaml);
//  - the block weights: for the bright query images of that condition, the similarity to a
//    reference is the weighted sum of the blocks' dot products (GlobalBlocks) of their global
//    descriptors; the weights (as exp(theta), from the model's own similarity) minimise the
//    InfoNCE over the references with the references within `radius_m` as positives, by Adam.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "experiments/train_features.h"
#include "matcher/torch_model.h"

namespace janus::experiments {

struct LogisticFit {
  std::vector<double> mean, std, weights;  // Standardisation, then weights.
  double bias = 0;
  double accuracy = 0;  // On the data fitted.
};

// `x`: n rows of d features; `y`: 0 or 1 each. InputError for no rows, rows of other lengths or
// only one class.
LogisticFit FitLogistic(const std::vector<std::vector<double>>& x, const std::vector<int>& y, int iterations = 3000,
                        double learning_rate = 0.1, double l2 = 1e-3);

// One query set against its references: components[j](q, r) is block j's dot product, and
// positives(q, r) says whether r is a correct place for q.
struct BlockSimilaritySet {
  std::vector<Eigen::MatrixXd> components;
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> positives;
};

struct BlockWeightFit {
  std::vector<double> weights;  // One per block; 1 each is the descriptor's own cosine.
  double first_loss = 0, last_loss = 0;
};

// Adam on log-weights from all ones (the similarity scaled by 1 / temperature). InputError for
// no set, sets of other block counts or no query with a positive.
BlockWeightFit FitBlockWeights(const std::vector<BlockSimilaritySet>& sets, int iterations, double learning_rate,
                               double temperature = 0.02);

struct TrainGateOptions {
  std::filesystem::path model;   // A model with a cell VLAD (v12's kind).
  std::filesystem::path output;  // The model YAML written: its keys plus the gate.
  std::vector<std::filesystem::path> datasets;
  std::string reference = "t0/rear";  // traverse/camera, in every dataset.
  std::string condition = "dawn_winter";  // What the gate detects (a traverse condition).
  double radius_m = 60;    // Positives: references within this of the query.
  int iterations = 100;    // Adam steps of the block weights.
  double learning_rate = 0.05;
  int threads = 0;         // 0 = all cores.
  ModelProvenance provenance;
  void Check() const;
};

struct TrainGateSummary {
  std::filesystem::path model;
  long images = 0, condition_images = 0, queries = 0;
  double gate_accuracy = 0;
  double first_loss = 0, last_loss = 0;
  double seconds = 0;
};

TrainGateSummary TrainGate(const TrainGateOptions& options);

}  // namespace janus::experiments
