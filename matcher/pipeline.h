// The matching pipeline as library calls (used by `janus extract/match/export` and the
// sweep runner): load a traverse (dataset traverse through the feature store, or a
// seq2single precomputed folder), compute keypoints and their depths once per frame,
// retrieve top-N candidates by global descriptor, run a PlaceMatcher.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "matcher/feature_extractor.h"
#include "matcher/feature_store.h"
#include "matcher/global_descriptor.h"
#include "matcher/keypoints.h"
#include "matcher/learned_model.h"
#include "matcher/place_matcher.h"
#include "matcher/retrieval.h"

namespace janus {

// Where a traverse comes from: a dataset traverse/camera or a seq2single folder + name.
struct TraverseSource {
  std::filesystem::path dataset;          // Dataset root (dataset mode).
  std::string traverse;                   // Traverse name (dataset mode).
  std::string camera = "front";           // Camera (dataset mode).
  std::filesystem::path seq2single_root;  // Root holding imgGlobalDesc/, kpDesc_C5Tensor/, depthData/.
  std::string name;                       // <name> inside the seq2single root ("" = the only one).
  bool is_seq2single() const { return !seq2single_root.empty(); }
  std::string Describe() const;
  // Dataset mode: `traverse` of the dataset at `dataset`, camera `camera`.
  static TraverseSource InDataset(std::filesystem::path dataset, std::string traverse, std::string camera = "front");
};

struct LoadOptions {
  FeatureExtractorOptions features;       // Dataset mode: how tensors are computed.
  std::filesystem::path store_root;       // Feature store root ("" = <dataset>/cache/features).
  bool overwrite_features = false;        // Re-extract even if the store entry exists.
  bool load_depth = true;                 // Read depth (dataset depth/ or depthData/<name>.npz).
  KeypointDepthOptions depth;             // Where keypoint depths are sampled.
  int threads = 0;                        // 0 = all cores.
};

// A loaded traverse: the MatchTraverse plus whatever owns its memory.
struct LoadedTraverse {
  TraverseSource source;
  MatchTraverse match;
  std::unique_ptr<Dataset> dataset;             // Dataset mode.
  std::unique_ptr<FeatureStore> store;          // Dataset mode (memory-mapped tensors).
  std::vector<DenseTensor> owned;               // seq2single mode (tensors in memory).
  std::optional<GlobalDescriptors> global;      // Imported global descriptors (seq2single).
  std::vector<std::string> warnings;            // E.g. TinyGridWarning (also logged).
};

// Cells below which a feature grid is "tiny": with rows x cols < 64 the C keypoints of a
// frame share at most rows x cols locations and VLAD pools as few local descriptors.
constexpr int kMinGridCells = 64;
// A warning naming `what`, the grid and the fix (import the images larger) when `tensor`'s
// grid has fewer than kMinGridCells cells; "" otherwise. The grid of a stride-s extractor is
// (H / s) x (W / s) of the dataset's images whatever the extractor's working size.
std::string TinyGridWarning(const TensorView& tensor, const std::string& what);

// The MatchTraverse of a feature store's frames (memory-mapped; `store` must outlive it), with
// keypoints, and the dataset provenance (traverse, camera) matchers that need labels use.
// The one place a traverse is rebuilt from the store (LoadTraverse, the sweep runner).
MatchTraverse MatchTraverseFromStore(const FeatureStore& store, const Dataset& dataset,
                                     const std::string& traverse, const std::string& camera,
                                     const std::string& name, int threads);

// Loads a traverse; InputError for a missing folder/frame, tensors of different shapes or a
// depth map of the wrong size.
std::unique_ptr<LoadedTraverse> LoadTraverse(const TraverseSource& source, const LoadOptions& options);

// Lists the <name>s of a seq2single root (from kpDesc_C5Tensor/).
std::vector<std::string> Seq2SingleNames(const std::filesystem::path& root);

struct PipelineOptions {
  RetrievalOptions retrieval;             // top_n.
  VladOptions vlad;                       // Used when a side has no imported descriptors.
  const LearnedModel* learned = nullptr;  // When set: its global head instead of VLAD.
  int retrieved_list = 20;                // Length of the ranked list kept for recall@N.
  int threads = 0;
  void Check() const;
};

struct PipelineResult {
  std::vector<MatchResult> matches;       // [query]
  std::vector<std::vector<int>> retrieved;  // [query] ranked retrieval list (retrieved_list long)
  std::string global_source;              // "imported" or "vlad"
};

// Global descriptors of both sides (imported when both have them, else VLAD: `codebook` when
// given, e.g. from a cache, else learnt on the reference), top-N retrieval, then `matcher`
// over every query.
PipelineResult RunPipeline(const LoadedTraverse& reference, const LoadedTraverse& query,
                           PlaceMatcher& matcher, const PipelineOptions& options,
                           const Vlad* codebook = nullptr);

// Writes a traverse in seq2single's layout under `root`: kpDesc_C5Tensor/<name>/NNNNNNN.npz,
// depthData/<name>.npz (N x H x W float32, when the traverse has depth) and
// imgGlobalDesc/<name>.npz (N x D; VLAD with `vlad` learnt on this traverse unless `codebook`
// is given).
void ExportSeq2Single(const LoadedTraverse& traverse, const std::filesystem::path& root,
                      const std::string& name, const VladOptions& vlad,
                      const Vlad* codebook = nullptr);

}  // namespace janus
