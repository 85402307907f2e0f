// janus match: Retrieve top-N candidates and match queries against references.
#include "apps/commands.h"

namespace janus::apps {

void RegisterMatch(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("match", "Retrieve top-N candidates and match queries against references");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("match", "retrieval and seq2single matching (issue 4)"); });
}

}  // namespace janus::apps
