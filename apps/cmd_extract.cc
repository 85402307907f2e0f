// janus extract: Extract dense feature tensors into the feature store.
#include "apps/commands.h"

namespace janus::apps {

void RegisterExtract(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("extract", "Extract dense feature tensors into the feature store");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("extract", "dense feature extraction (issue 4)"); });
}

}  // namespace janus::apps
