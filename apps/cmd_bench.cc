// janus bench: benchmarks that print figures (see docs/performance.md).
#include "apps/commands.h"

namespace janus::apps {

void RegisterBench(CLI::App* app) {
  CLI::App* bench = app->add_subcommand("bench", "Run a benchmark and print its figures");
  bench->require_subcommand(1);
  RegisterBenchRender(bench);
  RegisterBenchMatch(bench);
  RegisterBenchSweep(bench);
  RegisterBenchFeatures(bench);
  RegisterBenchDepth(bench);
}

}  // namespace janus::apps
