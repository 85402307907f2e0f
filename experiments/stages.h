// The retrieval stages a sweep shares between its units, each a function of its inputs and
// the stage cache (experiments/cache.h) that owns its cache key: the runner and the Slurm
// planning step call these, and no other code builds their keys. (The per-unit stages,
// keypoint depths and distances, are the runner's alone: experiments/runner.cc.)
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "experiments/cache.h"
#include "matcher/dense_tensor.h"
#include "matcher/global_descriptor.h"

namespace janus::experiments {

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

// The two stages' cache keys (exposed for their tests).
std::string VladStageKey(const std::filesystem::path& ref_store, const VladOptions& vlad);
std::string GlobalStageKey(const std::filesystem::path& store, const std::string& retrieval_key,
                           bool halves_exchanged = false);

}  // namespace janus::experiments
