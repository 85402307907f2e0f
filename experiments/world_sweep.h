// Sweeps that generate their own data: `world:` in a sweep YAML names a world YAML
// (sim/world_options.h) instead of an existing dataset, and `world_axis:` varies one numeric
// key of it, so a sweep can vary the world itself (how distinct its facades are, how dense
// its trees, how long its route):
//
//   name: spread
//   world: scenes/train/val_long.yaml
//   world_axis: {key: density.facade_colour_spread, values: [0, 1, 4]}
//   ...the rest of a sweep YAML (reference, queries, features, methods, d, l, ...)
//
// Each value is one variant: <output>/worlds/<label>/world.yaml (the world YAML with that
// value; the label is the key's last part and the value, e.g. facade_colour_spread_4),
// its dataset in <output>/worlds/<label>/dataset (generated once, reused while the world is
// the same: generated.key, as the paper job's), and the ordinary sweep over it with
// <output>/worlds/<label> as its output. The variants' rows, each with a column named by the
// key, are merged into <output>/results.sqlite and results.csv, and <output>/index.html
// draws every method's recall at the sweep's radius (seq2single's best cell) against the
// value, beside the chance level of each variant. Without world_axis the one dataset is
// <output>/dataset and the sweep's output is <output> itself.
//
// Such a sweep runs in one process: --shard, --merge, --no-merge and --slurm are refused
// (generate the datasets with `janus generate` and sweep each with `dataset:` to shard it).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/results_db.h"
#include "experiments/runner.h"
#include "experiments/sweep_spec.h"
#include "sim/world_options.h"

namespace janus::experiments {

struct WorldVariant {
  std::string label;       // Folder name under <output>/worlds ("" without world_axis).
  double value = 0;        // The world_axis key's value (0 without world_axis).
  std::string world_yaml;  // The world YAML with that value.
  sim::WorldSpec world;    // It, loaded and checked.
  SweepSpec sweep;         // The ordinary sweep over its dataset.
};

// The variants of a sweep with `world:`; InputError naming the world file, the key and the
// constraint when a value makes an invalid world (unknown key, out of range), before anything
// is written.
std::vector<WorldVariant> PlanWorldVariants(const SweepSpec& spec);

struct WorldSweepSummary {
  std::vector<SweepSummary> variants;   // One per value, in the order of world_axis.values.
  int datasets_generated = 0;           // Variants whose dataset this run rendered.
  std::filesystem::path database;       // <output>/results.sqlite with the key column
                                        // ("" without world_axis: the variant's own).
  std::filesystem::path report;         // <output>/index.html.
  std::string BriefReport() const;
};

// Generates what is missing and runs every variant, then merges and reports.
WorldSweepSummary RunWorldSweep(const SweepSpec& spec, const RunOptions& options);

// The merged rows of the variants (PlanWorldVariants(spec)), each with the world_axis key as a
// column; InputError naming the first variant that has not finished. The report over them is
// experiments/figures.h WriteWorldSweepReport.
std::vector<ResultRow> CollectWorldRows(const SweepSpec& spec, const std::vector<WorldVariant>& variants);

}  // namespace janus::experiments
