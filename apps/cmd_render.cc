// janus render: Re-render a dataset (a traverse, a camera, a frame range).
#include "apps/commands.h"

namespace janus::apps {

void RegisterRender(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("render", "Re-render a dataset (a traverse, a camera, a frame range)");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("render", "re-rendering a dataset (issue 3)"); });
}

}  // namespace janus::apps
