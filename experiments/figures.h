// Figures, tables and the HTML report of one sweep, from its result rows
// (analysis/report: gnuplot figures, HtmlReport).
#pragma once

#include <filesystem>
#include <vector>

#include "experiments/results_db.h"
#include "experiments/runner.h"
#include "experiments/sweep_spec.h"
#include "experiments/world_sweep.h"

namespace janus::experiments {

// Writes <output>/figures/*.{png,pdf,svg} and <output>/index.html; returns the report path.
// Figures chosen from the sweep's axes: recall vs radius per query traverse (every method;
// seq2single cells when the grid is small, else its best cell), d x l heatmaps and 3-D
// surfaces per (query, depth source, skip), recall over noise severity x d, recall over
// alpha x d; tables of the best cells; the resolved configuration; stage timings.
std::filesystem::path WriteSweepReport(const SweepSpec& spec, const std::vector<ResultRow>& rows,
                                       const std::vector<StageTiming>& timings);

// <output>/index.html of a sweep over a world parameter (world_sweep.h): per query traverse,
// each method's recall at the sweep's radius (sequence matchers: the best cell over d, l and
// skip) against the key's value, beside chance; a table of them; a link to each variant's
// report. `rows` are CollectWorldRows'. Returns the report path.
std::filesystem::path WriteWorldSweepReport(const SweepSpec& spec, const std::vector<WorldVariant>& variants,
                                            const std::vector<ResultRow>& rows);

// The resolved sweep as YAML text (written next to the results as sweep.resolved.yaml).
std::string ResolvedSweepYaml(const SweepSpec& spec);

}  // namespace janus::experiments
