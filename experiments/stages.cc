#include "experiments/stages.h"

namespace fs = std::filesystem;

namespace janus::experiments {

std::string VladStageKey(const fs::path& ref_store, const VladOptions& vlad) {
  return "vlad;store=" + ref_store.string() + ";" + vlad.ConfigString();
}

std::string GlobalStageKey(const fs::path& store, const std::string& retrieval_key, bool halves_exchanged) {
  return "global;store=" + store.string() + ";vlad=" + retrieval_key + (halves_exchanged ? ";halves_exchanged" : "");
}

Vlad VladStage(StageCache& cache, const fs::path& ref_store, const std::vector<TensorView>& ref_tensors,
               const VladOptions& vlad, std::string* retrieval_key) {
  *retrieval_key = VladStageKey(ref_store, vlad);
  const fs::path entry = cache.GetOrBuild("vlad", *retrieval_key, [&](const fs::path& tmp) {
    Vlad::Train(ref_tensors, vlad).Save(tmp / "vlad.npz");
  });
  return Vlad::Load(entry / "vlad.npz", vlad);
}

GlobalDescriptors GlobalStage(StageCache& cache, const fs::path& store, const std::string& retrieval_key,
                              bool halves_exchanged, const std::function<GlobalDescriptors()>& encode) {
  const fs::path entry = cache.GetOrBuild("global", GlobalStageKey(store, retrieval_key, halves_exchanged),
                                          [&](const fs::path& tmp) { SaveGlobalDescriptors(tmp / "global.npz", encode()); });
  return LoadGlobalDescriptors(entry / "global.npz");
}

}  // namespace janus::experiments
