// Ground truth for a (reference, query) pair of traverses.
//
// From positions: the ground-truth frame of a query is the reference frame nearest to the
// query's position; a match is correct at radius r when it lies within r metres of that
// frame. From a CSV (imported image folders, VPR-Bench layout): rows `query,ref[,ref...]`
// list the reference frames that count as correct; radius does not apply.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace janus {

class Dataset;

struct GroundTruth {
  std::string source;                               // "positions", a CSV path, "covisibility", ...
  std::vector<Eigen::Vector2d> reference_positions;  // [ref frame] x, y metres; empty if unknown.
  std::vector<Eigen::Vector2d> query_positions;      // [query frame]; empty if unknown.
  // [query] reference frames that are correct; with positions, {nearest frame}. Empty for a
  // query without any correct reference (it still counts: every match of it is wrong).
  std::vector<std::vector<int>> correct;

  bool has_positions() const { return !reference_positions.empty(); }
  int num_queries() const { return static_cast<int>(correct.size()); }
  // Whether reference frame `match` (-1 = miss, always wrong) is correct for `query` at
  // radius r (metres; ignored without positions).
  bool IsCorrect(int query, int match, double radius_m) const;
};

// Nearest reference frame (ties: lowest index) to each query position.
GroundTruth GroundTruthFromPositions(const std::vector<Eigen::Vector2d>& reference,
                                     const std::vector<Eigen::Vector2d>& query);

// Positions (x, y of world_from_vehicle) of both traverses from poses.csv.
GroundTruth GroundTruthFromDataset(const Dataset& dataset, const std::string& ref_traverse,
                                   const std::string& query_traverse);

// Reads a CSV of rows `query,ref[,ref...]` (frame indices; an optional header line whose
// first field is not a number is skipped). InputError naming the file:line for a frame
// outside [0, num_query) / [0, num_ref), a duplicate query row, or a malformed field.
// Queries without a row have no correct reference.
GroundTruth ReadGroundTruthCsv(const std::filesystem::path& path, int num_query, int num_ref);
void WriteGroundTruthCsv(const std::filesystem::path& path, const GroundTruth& gt);

// Where a dataset keeps the ground-truth CSV of a query traverse against a reference:
// <dataset>/<query>/ground_truth_<ref>.csv (written by `janus import`).
std::filesystem::path GroundTruthCsvPath(const Dataset& dataset, const std::string& ref_traverse,
                                         const std::string& query_traverse);

}  // namespace janus
