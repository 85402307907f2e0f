// janus extract: Extract dense feature tensors into the feature store.
#include <iostream>

#include "apps/commands.h"
#include "apps/matcher_flags.h"
#include "core/dataset.h"
#include "core/logging.h"
#include "matcher/feature_store.h"
#include "matcher/pipeline.h"

namespace janus::apps {

void RegisterExtract(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("extract", "Extract dense feature tensors into the feature store");
  struct Args {
    std::string dataset;
    std::vector<std::string> traverses, cameras;
    bool overwrite = false;
    FeatureFlags features;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("dataset", a->dataset, "Dataset folder")->required();
  cmd->add_option("--traverse", a->traverses, "Traverse(s) (default: all)");
  cmd->add_option("--camera", a->cameras, "Camera(s) (default: all of each traverse)");
  cmd->add_flag("--overwrite", a->overwrite, "Re-extract even if the store entry exists");
  a->features.Add(cmd);
  cmd->callback([a] {
    const FeatureExtractorOptions options = a->features.Resolve();  // checks --store first
    const Dataset ds = Dataset::Open(a->dataset);
    const auto extractor = FeatureExtractor::Create(options);
    const auto root = a->features.store.empty() ? DefaultFeatureStoreRoot(ds) : std::filesystem::path(a->features.store);
    const auto traverses = a->traverses.empty() ? ds.info().traverses : a->traverses;
    for (const auto& t : traverses) {
      const TraverseInfo info = ds.ReadTraverse(t);
      for (const auto& c : a->cameras.empty() ? info.cameras : a->cameras) {
        const auto folder = ExtractTraverse(ds, t, c, *extractor, root, a->overwrite);
        const auto store = FeatureStore::Open(folder);
        const auto& h = store->header();
        std::cout << t << "/" << c << ": " << h.num_frames << " frames, " << h.rows << "x" << h.cols
                  << "x" << h.channels << " (stride " << h.stride << ") -> " << folder.string() << "\n";
        if (h.num_frames > 0) {
          const std::string w = TinyGridWarning(store->Frame(0), t + "/" + c);
          if (!w.empty()) JANUS_LOG_WARN("{}", w);
        }
      }
    }
  });
}

}  // namespace janus::apps
