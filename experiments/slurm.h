// A sweep as a Slurm job array (docs/cluster.md).
//
//   janus sweep SWEEP.yaml --slurm --shards N [--partition P --time T --cpus-per-task C
//                           --mem M --account A --sbatch-option X ...] [--dry-run]
//   janus sweep --status DIR
//   janus sweep --resume DIR
//
// SubmitSweep plans the sweep, extracts the features of the reference and of every query
// traverse once in the submitting process (the planning step: shards then only read the
// feature store, so no stage shared by several shards is computed concurrently), writes a
// self-contained job folder (<output>/slurm by default):
//   sweep.yaml     the resolved sweep (absolute dataset and output paths);
//   array.sbatch   one array task per shard: janus sweep sweep.yaml --shard $ID/N --no-merge;
//   merge.sbatch   janus sweep sweep.yaml --merge, submitted with --dependency=afterok:<array>
//                  and --kill-on-invalid-dep=yes (a failed shard cancels it: no partial report);
//   submit.sh      the same two sbatch calls, to submit by hand;
//   job.yaml       the submissions (array and merge job ids, which shards), for --status and
//                  --resume;
//   logs/          shard_<i>.out and merge.out (Slurm's output files);
//   state/         shard_<i>.rc and merge.rc: each task's exit code, written when it ends.
// and submits the array and the merge job with `sbatch --parsable`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/sweep_spec.h"

namespace janus::experiments {

struct SlurmOptions {
  int shards = 0;                 // Array tasks; 0 = one per work unit. Capped at the units.
  std::string partition;          // sbatch --partition ("" = the cluster's default).
  std::string time;               // sbatch --time per task, e.g. "02:00:00" ("" = default).
  int cpus_per_task = 0;          // sbatch --cpus-per-task (0 = not given).
  std::string mem;                // sbatch --mem, e.g. "8G" ("" = not given).
  std::string account;            // sbatch --account ("" = not given).
  std::vector<std::string> sbatch_options;  // Extra sbatch options, verbatim ("--qos=long").
  int threads = 0;                // Shard threads (0 = cpus_per_task if given, else all cores).
  bool report = true;             // The merge job writes figures and the HTML report.
  bool dry_run = false;           // Write the job folder, do not submit.
  std::filesystem::path job_dir;  // "" = <output>/slurm.
  std::filesystem::path janus_binary;  // "" = this executable.
  void Check() const;
};

struct SlurmSubmission {
  std::filesystem::path job_dir;
  int shards = 0;                 // Shards of the sweep.
  std::vector<int> submitted;     // Shards submitted by this call.
  std::string array_job_id;       // "" on a dry run or when no shard was submitted.
  std::string merge_job_id;       // "" on a dry run.
  // What was written or submitted, and how to follow it (squeue, scontrol, --status).
  std::string BriefReport() const;
};

// Plans the sweep, runs the planning step, writes the job folder and submits it.
// InputError for bad input (no dataset, a job folder with submissions already there).
SlurmSubmission SubmitSweep(const SweepSpec& spec, const SlurmOptions& options);

struct ShardStatus {
  int index = 0;
  int units_total = 0;        // Work units of this shard.
  int units_done = 0;         // Unit files present in <output>/units.
  std::string state;          // done, running, failed, pending.
  std::string job_id;         // Slurm job id of its latest array task ("<array>_<i>"), or "".
  std::string slurm_state;    // Scheduler state (COMPLETED, FAILED...) or "" if unknown.
  int exit_code = -1;         // From state/shard_<i>.rc, -1 if absent.
};

struct SweepJobStatus {
  std::filesystem::path job_dir;
  std::string sweep;                 // Sweep name.
  std::vector<ShardStatus> shards;
  int units_total = 0;
  int units_done = 0;
  std::string merge_state;           // done, running, failed, pending.
  std::string merge_job_id;
  std::string merge_slurm_state;
  bool scheduler_reachable = false;  // scontrol answered.
  std::string Report() const;
};

// Per-shard state from the shards' own outputs (unit files, exit codes) and, when the
// scheduler answers, `scontrol show job`.
SweepJobStatus ReadSweepJobStatus(const std::filesystem::path& job_dir);

// Resubmits the shards that did not finish (an array of just those) and a new merge job
// depending on it. InputError when a shard is still pending or running.
SlurmSubmission ResumeSweep(const std::filesystem::path& job_dir, bool dry_run);

}  // namespace janus::experiments
