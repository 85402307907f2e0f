// The stages of a sweep, each a function of its inputs and the stage cache
// (experiments/cache.h) that owns its cache key: the retrieval stages a sweep shares between
// its units (vlad, global; the runner and the Slurm planning step call them) and the
// per-unit stages (kpdepth, dist; the runner). No other code builds their keys. (`janus
// match` caches its VLAD codebook under a key of its own, apps/cmd_match.cc: a store it reads
// may be rewritten in place by `janus extract --overwrite`, so its key holds the tensors'
// write time, where a sweep's stores are never rewritten under the same folder.)
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "experiments/cache.h"
#include "experiments/sweep_spec.h"
#include "matcher/dense_tensor.h"
#include "matcher/feature_extractor.h"
#include "matcher/feature_store.h"
#include "matcher/global_descriptor.h"
#include "matcher/retrieval.h"
#include "matcher/seq2single.h"

namespace janus::experiments {

// The stage cache of `dataset`: <dataset>/cache/stages, checked to lie inside the dataset
// (like cache/features, it is written there and stays with the dataset).
StageCache DatasetStageCache(const Dataset& dataset);

// Stage "features": the dense tensors of the traverse camera `tc` of `dataset` by `extractor`,
// extracted into their feature store under `store_root` on a miss (matcher/feature_store.h
// ExtractTraverse: the store's folder is keyed by the traverse, the camera and the extractor's
// configuration), then opened.
struct StoredFeatures {
  std::filesystem::path folder;
  std::unique_ptr<FeatureStore> store;
  std::vector<TensorView> Frames() const;  // Every frame's tensor (views into the store).
};
StoredFeatures FeaturesStage(const Dataset& dataset, const TraverseCamera& tc, const FeatureExtractor& extractor,
                             const std::filesystem::path& store_root);

// Stage "vlad": the VLAD codebook trained on the reference traverse's tensors (its feature
// store folder `ref_store`), loaded from the cache or trained and cached. *retrieval_key gets
// the stage's key, which is the retrieval's part of every global and distance key.
Vlad VladStage(StageCache& cache, const std::filesystem::path& ref_store,
               const std::vector<TensorView>& ref_tensors, const VladOptions& vlad, std::string* retrieval_key);

// Stage "global": the global descriptors of the traverse whose feature store is `store`
// under the retrieval `retrieval_key` (VladStage's, or the learned head's), with the image
// halves exchanged when `halves_exchanged` (a learned image-branch head, cameras looking
// opposite ways); `encode` computes them when the cache has none.
GlobalDescriptors GlobalStage(StageCache& cache, const std::filesystem::path& store,
                              const std::string& retrieval_key, bool halves_exchanged,
                              const std::function<GlobalDescriptors()>& encode);

// Stage "kpdepth": the depth of every reference keypoint (`ref`'s keypoints, the traverse
// camera `reference` of `dataset`, whose feature store is `ref_store`) from the depth source
// `source`, [frame][channel] in metres (0 where the source has none).
std::vector<std::vector<float>> KeypointDepthStage(StageCache& cache, const std::filesystem::path& ref_store,
                                                   const NamedDepthSource& source, bool sample_cell_centre,
                                                   const Dataset& dataset, const TraverseCamera& reference,
                                                   const MatchTraverse& ref, const MountedCamera& ref_calib,
                                                   int threads);

// Stage "dist": seq2single's per-query distances (matcher/seq2single.h ComputeDistances) of
// every query frame against its retrieved candidates over the widest window `windows`
// allows, under the retrieval `retrieval_key` with `top_n` candidates.
std::vector<QueryDistances> DistancesStage(StageCache& cache, const std::filesystem::path& ref_store,
                                           const std::filesystem::path& query_store,
                                           const std::string& retrieval_key, int top_n, const WindowSpec& windows,
                                           const MatchTraverse& ref, const MatchTraverse& query,
                                           const Retrieval& retrieval, int threads);

// The stages' cache keys (exposed for their tests).
std::string VladStageKey(const std::filesystem::path& ref_store, const VladOptions& vlad);
std::string GlobalStageKey(const std::filesystem::path& store, const std::string& retrieval_key,
                           bool halves_exchanged = false);
std::string KeypointDepthStageKey(const std::filesystem::path& ref_store, const NamedDepthSource& source,
                                  bool sample_cell_centre);
std::string DistancesStageKey(const std::filesystem::path& ref_store, const std::filesystem::path& query_store,
                              const std::string& retrieval_key, int top_n, const WindowSpec& windows);

}  // namespace janus::experiments
