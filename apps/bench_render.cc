// janus bench render.
#include "apps/commands.h"

namespace janus::apps {

void RegisterBenchRender(CLI::App* bench) {
  CLI::App* cmd = bench->add_subcommand("render", "Benchmark: rendering frames per second (issue 3)");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("bench render", "rendering frames per second (issue 3)"); });
}

}  // namespace janus::apps
