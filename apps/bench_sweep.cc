// janus bench sweep.
#include "apps/commands.h"

namespace janus::apps {

void RegisterBenchSweep(CLI::App* bench) {
  CLI::App* cmd = bench->add_subcommand("sweep", "Benchmark: grid evaluation cost (issue 6)");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("bench sweep", "grid evaluation cost (issue 6)"); });
}

}  // namespace janus::apps
