// janus bench match.
#include "apps/commands.h"

namespace janus::apps {

void RegisterBenchMatch(CLI::App* bench) {
  CLI::App* cmd = bench->add_subcommand("match", "Benchmark: time per query of seq2single (issue 4)");
  cmd->allow_extras();
  cmd->callback([] { NotBuilt("bench match", "time per query of seq2single (issue 4)"); });
}

}  // namespace janus::apps
