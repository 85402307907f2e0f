// janus sweep: Run a parameter sweep from a sweep YAML.
#include "apps/commands.h"

namespace janus::apps {

void RegisterSweep(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("sweep", "Run a parameter sweep from a sweep YAML");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("sweep", "parameter sweeps (issue 6)"); });
}

}  // namespace janus::apps
