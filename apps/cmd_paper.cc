// janus paper: Reproduce the paper's figures on the built-in default world.
#include "apps/commands.h"

namespace janus::apps {

void RegisterPaper(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("paper", "Reproduce the paper's figures on the built-in default world");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("paper", "the paper's six presets on the default world (issue 6)"); });
}

}  // namespace janus::apps
