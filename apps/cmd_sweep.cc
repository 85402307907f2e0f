// janus sweep: run a parameter sweep from a sweep YAML (experiments/runner.h).
//
//   janus sweep SWEEP.yaml [--shard i/N] [--no-merge] [--merge] [--threads N] [--no-report]
//   janus sweep SWEEP.yaml --slurm [--shards N] [--partition P] [--time T] [--cpus-per-task C]
//               [--mem M] [--account A] [--sbatch-option X]... [--dry-run]   (experiments/slurm.h)
//   janus sweep --status DIR | --resume DIR [--dry-run]
// A sweep YAML with world: generates its datasets first (experiments/world_sweep.h).
#include <cstdio>
#include <string>

#include "apps/commands.h"
#include "core/error.h"
#include "core/safe_path.h"
#include "experiments/runner.h"
#include "experiments/slurm.h"
#include "experiments/sweep_spec.h"
#include "experiments/world_sweep.h"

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
  // Slurm (experiments/slurm.h).
  bool slurm = false;
  experiments::SlurmOptions slurm_options;
  std::string status_dir;
  std::string resume_dir;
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
  cmd->add_option("spec", args->spec, "Sweep YAML (docs/experiments.md)");
  cmd->add_option("--shard", args->shard, "Run shard i of N (i/N, 0-based); merge later");
  cmd->add_flag("--merge", args->merge_only, "Only merge finished units into the results");
  cmd->add_flag("--no-merge", args->no_merge, "Run units but do not merge (cluster shards)");
  cmd->add_flag("--no-report", args->no_report, "Skip figures and the HTML report");
  cmd->add_option("--threads", args->threads, "Worker threads (0 = all cores)");
  cmd->add_option("-o,--output", args->output, "Output folder (overrides the YAML's output)");
  auto& so = args->slurm_options;
  cmd->add_flag("--slurm", args->slurm, "Submit as a Slurm job array + merge job (docs/cluster.md)");
  cmd->add_option("--shards", so.shards, "Slurm array tasks (default: one per work unit)");
  cmd->add_option("--partition", so.partition, "sbatch --partition");
  cmd->add_option("--time", so.time, "sbatch --time per task (e.g. 02:00:00)");
  cmd->add_option("--cpus-per-task", so.cpus_per_task, "sbatch --cpus-per-task (also shard threads)");
  cmd->add_option("--mem", so.mem, "sbatch --mem (e.g. 8G)");
  cmd->add_option("--account", so.account, "sbatch --account");
  cmd->add_option("--sbatch-option", so.sbatch_options,
                  "Extra sbatch option, verbatim (repeatable, e.g. --sbatch-option=--qos=long)")
      ->allow_extra_args(false);
  cmd->add_flag("--dry-run", so.dry_run, "With --slurm/--resume: write the job folder, submit nothing");
  cmd->add_option("--status", args->status_dir, "Per-shard state and progress of a Slurm job folder");
  cmd->add_option("--resume", args->resume_dir, "Resubmit the unfinished shards of a Slurm job folder");
  cmd->callback([args] {
    if (!args->status_dir.empty()) {
      std::printf("%s", experiments::ReadSweepJobStatus(args->status_dir).Report().c_str());
      return;
    }
    if (!args->resume_dir.empty()) {
      const auto r = experiments::ResumeSweep(args->resume_dir, args->slurm_options.dry_run);
      if (r.submitted.empty() && r.merge_job_id.empty())
        std::printf("nothing to resume in %s\n", r.job_dir.string().c_str());
      else
        std::printf("%s", r.BriefReport().c_str());
      return;
    }
    if (args->spec.empty()) JANUS_INPUT_ERROR("janus sweep: the sweep YAML is required");
    if (!args->output.empty())
      CheckOutputFolder(args->output, "janus sweep --output", "output folder", /*from_file=*/false);
    if (args->slurm) {
      const experiments::RunOptions run = ParseRunOptions(*args);
      if (run.shard_count != 1 || run.merge_only || run.no_merge)
        JANUS_INPUT_ERROR("--slurm: --shard, --merge and --no-merge are chosen by the job itself");
      experiments::SlurmOptions o = args->slurm_options;
      o.threads = run.threads;
      o.report = run.report;
      if (o.shards < 0) JANUS_INPUT_ERROR("--shards " << o.shards << ": must be >= 1");
      if (o.cpus_per_task < 0)
        JANUS_INPUT_ERROR("--cpus-per-task " << o.cpus_per_task << ": must be >= 1");
      experiments::SweepSpec spec = experiments::LoadSweepSpec(args->spec);
      if (!args->output.empty()) spec.output = args->output;
      std::printf("%s", experiments::SubmitSweep(spec, o).BriefReport().c_str());
      return;
    }
    const experiments::RunOptions options = ParseRunOptions(*args);
    experiments::SweepSpec spec = experiments::LoadSweepSpec(args->spec);
    if (!args->output.empty()) spec.output = args->output;
    if (!spec.world.empty()) {
      std::printf("%s\n", experiments::RunWorldSweep(spec, options).BriefReport().c_str());
      return;
    }
    const auto summary = experiments::RunSweep(spec, options);
    std::printf("%s\n", summary.BriefReport().c_str());
  });
}

}  // namespace janus::apps
