// `janus paper`: the main job. Generates the paper world (the scale's world YAML with the
// paper's traverse set), then runs the seven presets on it (Figs. 4 and 6-9 of Garg et al.,
// ICRA 2019, and two janus extensions) and writes <output>/index.html linking every
// preset's report.
//
// Paper settings: reference = rear camera of a forward traverse in overcast_autumn;
// queries = front cameras of other forward traverses; top-5 from VLAD; d = 50 m for similar
// and 10 m for different conditions; l = 1 and 12.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "experiments/results_db.h"
#include "experiments/sweep_spec.h"
#include "sim/world_options.h"

namespace janus::experiments {

struct PaperOptions {
  std::string scale = "default";          // tiny | default | full | heldout[2|3] (scenes/<scale>.yaml).
  std::filesystem::path scenes_dir = "scenes";  // Where the world YAMLs are.
  std::filesystem::path output = "out/paper";   // Output folder.
  std::vector<std::string> presets;       // Presets to run (empty = all seven).
  int threads = 0;                        // 0 = all cores.
  // Dense features and retrieval of every preset: "learned" (the committed model trained in
  // simulation, models/janus-features-v14.yaml, with its global head for top-N) or
  // "builtin" (weight-free filter bank, VLAD top-N).
  std::string features = "learned";
  std::string model = "models/janus-features-v14.yaml";  // The learned model (features learned).
  // Overrides of every preset's top-N and sequence anchor (0 / unset: the preset's own, 20 and
  // start), for studies of the matcher on the paper world.
  int top_n = 0;
  std::optional<SequenceAnchor> sequence_anchor;
  // Override of seq2single's global weight g (SweepSpec::global_weight) of every preset; unset:
  // the presets' own, 2 with learned features and 0 (the paper's score) with builtin ones.
  std::optional<double> global_weight;
  void Check() const;
};

// The names of the seven presets, in report order.
const std::vector<std::string>& PaperPresetNames();

// The paper's world: the scale's world YAML with its traverses replaced by the paper set
// (reference, four condition queries, alpha interpolations toward night and winter).
sim::WorldSpec PaperWorld(const PaperOptions& options);

// One preset as a sweep over `dataset`, writing under `output`/<name>.
// With learned features its seq2single adds the global term (SweepSpec::global_weight, g = 2,
// chosen on the validation worlds); with any other, g = 0, the paper's score.
SweepSpec PaperPreset(const std::string& name, const std::filesystem::path& dataset,
                      const std::filesystem::path& output, int threads,
                      const FeatureExtractorOptions& features = {});
// The features of the presets for options.features (see PaperOptions).
FeatureExtractorOptions PaperFeatures(const PaperOptions& options);

// Generates a dataset from a world spec (world/scene.json, the layout, every frame
// rendered with VTK), unless `folder` already holds a complete dataset of exactly this
// spec (marker file generated.key). Returns true when it generated. `generator` is written
// to dataset.yaml (the paper job's own datasets: "janus paper"; a world sweep's: "janus sweep").
bool GenerateDatasetIfNeeded(const sim::WorldSpec& spec, const std::filesystem::path& folder,
                             const std::string& name, const std::string& generator = "janus paper");

// The paper run at a glance, one row per query traverse of the compare preset's rows (first
// row the header): chance within 30 and 60 m; the global top-1 (vlad_top1: the learned head
// or VLAD) within 60 m with its 95 % Wilson interval over the queries, and within 30 m;
// seq2single's best cell at 30 m over the grid presets' cells, and where it lies; that best
// cell less the global top-1 at 30 m; and l = 12 and l = 1 at the best cell's d, depth source
// and skip. "-" where the rows lack a value. Empty when the compare rows have no global top-1.
std::vector<std::vector<std::string>> PaperSummaryTable(const std::vector<ResultRow>& compare,
                                                        const std::vector<ResultRow>& grids);

struct PaperSummary {
  std::filesystem::path index;            // <output>/index.html
  std::vector<std::pair<std::string, double>> seconds;  // (stage, wall seconds)
};

PaperSummary RunPaper(const PaperOptions& options);

}  // namespace janus::experiments
