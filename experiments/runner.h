// The sweep runner (docs/experiments.md):
//   1. features of the reference and every query traverse, extracted once into the
//      dataset's feature store and reused;
//   2. VLAD codebook on the reference, global descriptors and top-N per query traverse,
//      cached by content (StageCache);
//   3. per (query traverse, depth source) work unit: keypoint depths of the reference
//      (cached), per-channel distances dist[q][f][k] of every query over the widest
//      window (cached, computed once for all depth sources), the whole d x l x skip grid
//      from them (matcher/seq2single.h EvaluateGrid), the other methods, and the metrics
//      of every cell. A unit's rows are written atomically to units/<key hash>.csv;
//   4. the merge: every unit's rows into results.sqlite and results.csv, then figures
//      and the HTML report.
// Killed at any point and restarted, the runner skips finished units and ends with the
// same results; `--shard i/N` runs only units with index % N == i, and a merge of all
// shards' units gives exactly the results of one run.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/results_db.h"
#include "experiments/sweep_spec.h"

namespace janus::experiments {

struct RunOptions {
  int shard_index = 0;   // This shard, 0-based (< shard_count).
  int shard_count = 1;   // Number of shards; 1 = the whole sweep.
  bool merge_only = false;  // Only merge finished units (fails if any is missing).
  bool no_merge = false;    // Run this shard's units but do not merge (cluster shards).
  bool report = true;       // Write figures and the HTML report after merging.
  int threads = 0;          // 0 = spec.threads (0 = all cores).
  void Check() const;
};

struct StageTiming {
  std::string stage;     // "features", "retrieval", "distances", "grid", ...
  double seconds = 0;    // Wall time spent in this run.
  long items = 0;        // Frames, queries or cells processed.
};

struct SweepSummary {
  std::filesystem::path output;       // Sweep output folder.
  std::filesystem::path database;     // results.sqlite ("" when not merged).
  std::filesystem::path csv;          // results.csv.
  std::filesystem::path report;       // index.html ("" when no report).
  int units_total = 0;                // Work units of the whole sweep.
  int units_run = 0;                  // Units computed by this run.
  int units_reused = 0;               // Units of this shard found finished.
  long cells = 0;                     // Grid cells evaluated by this run.
  std::vector<StageTiming> timings;
  std::string BriefReport() const;
};

// A unit of work: one query traverse against the reference with one depth source.
struct WorkUnit {
  int query_index = 0;
  int source_index = 0;
  std::string key;  // Canonical text; hashed into the unit file name.
};
std::vector<WorkUnit> PlanUnits(const SweepSpec& spec);
// The file a finished unit's rows are in: <output>/units/<hash of its key>.rows.
std::filesystem::path UnitPath(const SweepSpec& spec, const WorkUnit& unit);

// Runs (this shard of) the sweep. InputError for bad input before anything is written.
SweepSummary RunSweep(const SweepSpec& spec, const RunOptions& options);

// All rows of the finished units of a sweep output (InputError naming the missing units
// when `require_all` and some unit is unfinished).
std::vector<ResultRow> CollectUnitRows(const SweepSpec& spec, bool require_all);

}  // namespace janus::experiments
