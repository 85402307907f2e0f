// janus generate: Build a world from a world YAML, drive its traverses and render them.
#include "apps/commands.h"

namespace janus::apps {

void RegisterGenerate(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("generate", "Build a world from a world YAML, drive its traverses and render them");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("generate", "procedural world, traverses and VTK rendering (issue 3)"); });
}

}  // namespace janus::apps
