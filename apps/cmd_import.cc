// janus import: Import a real dataset (SYNTHIA-SEQS, image folders) into the dataset layout.
#include "apps/commands.h"

namespace janus::apps {

void RegisterImport(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("import", "Import a real dataset (SYNTHIA-SEQS, image folders) into the dataset layout");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("import", "importing SYNTHIA-SEQS and image folders (issue 4)"); });
}

}  // namespace janus::apps
