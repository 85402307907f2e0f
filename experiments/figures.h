// Figures, tables and the HTML report of one sweep, from its result rows
// (analysis/report: gnuplot figures, HtmlReport).
#pragma once

#include <filesystem>
#include <vector>

#include "experiments/results_db.h"
#include "experiments/runner.h"
#include "experiments/sweep_spec.h"

namespace janus::experiments {

// Writes <output>/figures/*.{png,pdf,svg} and <output>/index.html; returns the report path.
// Figures chosen from the sweep's axes: recall vs radius per query traverse (every method;
// seq2single cells when the grid is small, else its best cell), d x l heatmaps and 3-D
// surfaces per (query, depth source, skip), recall over noise severity x d, recall over
// alpha x d; tables of the best cells; the resolved configuration; stage timings.
std::filesystem::path WriteSweepReport(const SweepSpec& spec, const std::vector<ResultRow>& rows,
                                       const std::vector<StageTiming>& timings);

// The resolved sweep as YAML text (written next to the results as sweep.resolved.yaml).
std::string ResolvedSweepYaml(const SweepSpec& spec);

}  // namespace janus::experiments
