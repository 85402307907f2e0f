// janus sweep: run a parameter sweep from a sweep YAML (experiments/runner.h).
//
//   janus sweep SWEEP.yaml [--shard i/N] [--no-merge] [--merge] [--threads N] [--no-report]
#include <cstdio>
#include <string>

#include "apps/commands.h"
#include "core/error.h"
#include "experiments/runner.h"
#include "experiments/sweep_spec.h"

namespace janus::apps {
namespace {

struct SweepArgs {
  std::string spec;
  std::string shard = "0/1";
  bool merge_only = false;
  bool no_merge = false;
  bool no_report = false;
  int threads = 0;
  std::string output;
};

experiments::RunOptions ParseRunOptions(const SweepArgs& a) {
  experiments::RunOptions o;
  const size_t slash = a.shard.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    size_t p1 = 0, p2 = 0;
    o.shard_index = std::stoi(a.shard.substr(0, slash), &p1);
    o.shard_count = std::stoi(a.shard.substr(slash + 1), &p2);
    if (p1 != slash || p2 != a.shard.size() - slash - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    JANUS_INPUT_ERROR("--shard '" << a.shard << "': expected i/N with 0 <= i < N");
  }
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    JANUS_INPUT_ERROR("--shard '" << a.shard << "': violated constraint 0 <= i < N");
  o.merge_only = a.merge_only;
  o.no_merge = a.no_merge;
  o.report = !a.no_report;
  o.threads = a.threads;
  if (o.threads < 0) JANUS_INPUT_ERROR("--threads " << o.threads << ": must be >= 0");
  return o;
}

}  // namespace

void RegisterSweep(CLI::App* app) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = app->add_subcommand("sweep", "Run a parameter sweep from a sweep YAML");
  cmd->add_option("spec", args->spec, "Sweep YAML (docs/experiments.md)")->required();
  cmd->add_option("--shard", args->shard, "Run shard i of N (i/N, 0-based); merge later");
  cmd->add_flag("--merge", args->merge_only, "Only merge finished units into the results");
  cmd->add_flag("--no-merge", args->no_merge, "Run units but do not merge (cluster shards)");
  cmd->add_flag("--no-report", args->no_report, "Skip figures and the HTML report");
  cmd->add_option("--threads", args->threads, "Worker threads (0 = all cores)");
  cmd->add_option("-o,--output", args->output, "Output folder (overrides the YAML's output)");
  cmd->callback([args] {
    const experiments::RunOptions options = ParseRunOptions(*args);
    experiments::SweepSpec spec = experiments::LoadSweepSpec(args->spec);
    if (!args->output.empty()) spec.output = args->output;
    const auto summary = experiments::RunSweep(spec, options);
    std::printf("%s\n", summary.BriefReport().c_str());
  });
}

}  // namespace janus::apps
