// janus train vlad: the centres of a learned model's cell VLAD (LearnedModelInfo::cell_vlad),
// a spherical k-means of the network's unit cells on rendered worlds the network never trained
// on (docs/learning.md).
//
// The cells are sampled from every frame of the given traverse cameras (the same number from
// each frame, drawn by janus's RNG from the seed and the frame's place in the list, so the
// sample is the same for any thread count). The k-means (cosine similarity, hard assignment,
// each centre the normalised mean of its cells; an empty centre keeps its place) runs
// `iterations` rounds from `restarts` seeded draws of distinct cells, and keeps the centres
// with the highest mean cosine of a cell to its nearest centre. In double, in a fixed order.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "experiments/train_features.h"
#include "matcher/torch_model.h"

namespace janus::experiments {

struct SphericalKMeansOptions {
  int clusters = 16;
  int iterations = 30;
  int restarts = 3;
  uint64_t seed = 1;
  void Check() const;
};

struct SphericalKMeans {
  std::vector<float> centres;  // clusters x dims, row-major, unit rows.
  double mean_cosine = 0;      // Of a point to its nearest centre, for the centres kept.
};

// `points`: n x dims, row-major, unit rows. InputError for fewer points than clusters or rows
// that are not of unit length. Parallel over points in the assignment, deterministic.
SphericalKMeans FitSphericalKMeans(const std::vector<float>& points, int dims, const SphericalKMeansOptions& options,
                                   int threads);

struct TrainVladOptions {
  std::filesystem::path model;   // A facade_colour model (v10's kind).
  std::filesystem::path output;  // The model YAML written: its keys plus the cell VLAD.
  std::vector<std::filesystem::path> datasets;
  std::vector<std::string> cameras = {"t0/rear"};  // traverse/camera, in every dataset.
  SphericalKMeansOptions kmeans;
  long samples = 128000;       // Cells sampled in all (the same number from every frame), at most 1e6 (1 GB).
  double temperature = 30;     // cell_vlad_temperature.
  double scale = 0.1;          // cell_vlad_scale.
  double dark_scale = 0.5;     // cell_vlad_dark_scale.
  std::filesystem::path validation;  // As for janus train whitening: the global top-1 before and after.
  int threads = 0;                   // 0 = all cores.
  ModelProvenance provenance;
  void Check() const;
};

struct TrainVladSummary {
  std::filesystem::path model;
  long frames = 0, cells = 0;
  double mean_cosine = 0;
  double seconds = 0;
  ValidationPoint before, after;
};

// Samples the model's cells (progress on stderr), fits the centres and writes the model (the
// weights copied beside `output` when they lie elsewhere).
TrainVladSummary TrainVlad(const TrainVladOptions& options);

// janus train vlad-projection: the projection of a learned model's cell VLAD that its cells
// carry as context (LearnedModelInfo::cell_vlad_context_weight, docs/learning.md): the mean and
// leading principal axes of the unit half VLADs of the frames of the given traverse cameras
// (every step-th frame of the list in order, so that at most `samples` halves are used, the same
// for any thread count).
struct PrincipalAxes {
  std::vector<float> mean;        // dims values.
  std::vector<float> axes;        // count x dims, row-major, unit rows; each row's largest |value| positive.
  std::vector<double> variances;  // Of the points along each axis (divided by n - 1), descending.
  double explained = 0;           // Their sum over the points' total variance (0 when that is 0).
};

// `points`: n x dims, row-major. In double, from the eigen-decomposition of the centred points'
// Gram matrix when n <= dims, else of their scatter matrix; parallel over its rows,
// deterministic. InputError for fewer than 2 points, count outside [1, min(dims, n - 1)] or a
// non-finite value.
PrincipalAxes FitPrincipalAxes(const std::vector<float>& points, int dims, int count, int threads);

struct TrainVladProjectionOptions {
  std::filesystem::path model;   // A model with a cell VLAD (v12's kind and later).
  std::filesystem::path output;  // The model YAML written: its keys plus the VLAD context.
  std::vector<std::filesystem::path> datasets;
  std::vector<std::string> cameras = {"t0/rear", "t1/front", "t2/front", "t3/front"};  // traverse/camera.
  int dims = 64;        // cell_vlad_projection_dims.
  double weight = 0.05;  // cell_vlad_context_weight.
  long samples = 2048;  // Half VLADs used at most (2 a frame), 2 to 8192.
  int threads = 0;      // 0 = all cores.
  ModelProvenance provenance;
  void Check() const;
};

struct TrainVladProjectionSummary {
  std::filesystem::path model;
  long frames = 0, halves = 0;
  double explained = 0;
  double seconds = 0;
};

// Computes the half VLADs (progress on stderr), fits the axes and writes the model (the weights
// and centres copied beside `output` when they lie elsewhere).
TrainVladProjectionSummary TrainVladProjection(const TrainVladProjectionOptions& options);

}  // namespace janus::experiments
