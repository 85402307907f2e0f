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

// The frames of one traverse as a ground-truth CSV may name them: their number and, for
// imported image folders, the source file name of every frame in frame order (empty when
// unknown: then only indices resolve).
struct FrameNames {
  int num_frames = 0;
  std::vector<std::string> files;  // [frame] source file name ("0000000.jpg"); may be empty.
};

// The one parser of ground-truth CSVs (`janus import images --gt` and `janus evaluate
// --gt-csv`). Rows `query,ref[,ref...]`; each field names a frame by one rule:
//   - only digits (`0`, `0000012`): a 0-based frame index in the sorted order;
//   - anything else: a file name (`0000012.jpg`) or a stem (`img12`) of the traverse's
//     source files (a leading folder, `ref/0000012.jpg`, is dropped).
// A digit-only field is an InputError when it is ambiguous: an image whose numeric stem
// equals the number sits at another frame (files 1.jpg..N.jpg: `1` would be frame 1 = 2.jpg;
// write `1.jpg`). Line 1 is a header when its first field is neither a number nor a query
// file name. InputError naming file:line for an unknown name, a frame outside the traverse,
// a duplicate query row or a row without a reference. Queries without a row have no correct
// reference.
GroundTruth ReadGroundTruthCsv(const std::filesystem::path& path, const FrameNames& query,
                               const FrameNames& reference);
// Indices only (no file names known).
GroundTruth ReadGroundTruthCsv(const std::filesystem::path& path, int num_query, int num_ref);
void WriteGroundTruthCsv(const std::filesystem::path& path, const GroundTruth& gt);

// Where a dataset keeps the ground-truth CSV of a query traverse against a reference:
// <dataset>/<query>/ground_truth_<ref>.csv (written by `janus import`).
std::filesystem::path GroundTruthCsvPath(const Dataset& dataset, const std::string& ref_traverse,
                                         const std::string& query_traverse);

// The frames of a dataset traverse: num_frames from traverse.yaml and the source file names
// from <dataset>/<traverse>/source_files.txt (written by `janus import images`) when present.
FrameNames DatasetFrameNames(const Dataset& dataset, const std::string& traverse);
// Where a dataset keeps the source file names of a traverse (one per line, frame order).
std::filesystem::path SourceFilesPath(const std::filesystem::path& dataset_root,
                                      const std::string& traverse);

}  // namespace janus
