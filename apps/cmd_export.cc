// janus export: Export a traverse to another layout (seq2single).
#include "apps/commands.h"

namespace janus::apps {

void RegisterExport(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("export", "Export a traverse to another layout (seq2single)");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("export", "exporting to seq2single's layout (issue 4)"); });
}

}  // namespace janus::apps
