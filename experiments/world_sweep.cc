#include "experiments/world_sweep.h"

#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/csv.h"
#include "core/error.h"
#include "core/format.h"
#include "core/io.h"
#include "core/logging.h"
#include "core/options.h"
#include "experiments/figures.h"
#include "experiments/paper.h"
#include "sim/world_options.h"

namespace fs = std::filesystem;

namespace janus::experiments {
namespace {

// The world YAML text with `key` (dotted) set to `value`; the maps on the way are created
// when the file leaves them out (the world's defaults apply to everything else).
std::string WorldWithValue(const SweepSpec& spec, double value) {
  YAML::Node root = YAML::Clone(LoadYamlFile(spec.world));
  if (!root.IsMap()) JANUS_INPUT_ERROR(spec.world.string() << ": a world YAML must be a map");
  const std::vector<std::string> parts = SplitFields(spec.world_key, '.');
  YAML::Node node = root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node child = node[parts[i]];
    if (!child.IsDefined() || child.IsNull()) {
      node[parts[i]] = YAML::Node(YAML::NodeType::Map);
      child.reset(node[parts[i]]);
    }
    if (!child.IsMap())
      JANUS_INPUT_ERROR(spec.source_file.string()
                        << ": key 'world_axis.key' = '" << spec.world_key << "': '" << parts[i]
                        << "' of " << spec.world.string() << " is not a map");
    node.reset(child);
  }
  node[parts.back()] = ShortestDouble(value);
  YAML::Emitter e;
  e << YAML::Comment("janus sweep '" + spec.name + "': " + spec.world.string() + " with " +
                     spec.world_key + " = " + ShortestDouble(value));
  e << root;
  return std::string(e.c_str()) + "\n";
}

}  // namespace

std::vector<WorldVariant> PlanWorldVariants(const SweepSpec& spec) {
  spec.Check();
  if (spec.world.empty()) JANUS_INPUT_ERROR("sweep '" << spec.name << "' has no world: to generate");
  std::vector<WorldVariant> variants;
  auto variant_sweep = [&](const fs::path& dataset, const fs::path& output) {
    SweepSpec s = spec;
    s.world.clear();
    s.world_key.clear();
    s.world_values.clear();
    s.dataset = dataset;
    s.output = output;
    return s;
  };
  if (spec.world_key.empty()) {
    WorldVariant v;
    v.world_yaml = ReadFile(spec.world);
    v.world = sim::LoadWorldSpecFromString(v.world_yaml, spec.world.string());
    v.sweep = variant_sweep(spec.output / "dataset", spec.output);
    variants.push_back(v);
    return variants;
  }
  const std::string short_key = SplitFields(spec.world_key, '.').back();
  for (double value : spec.world_values) {
    WorldVariant v;
    v.value = value;
    v.label = short_key + "_" + ShortestDouble(value);
    v.world_yaml = WorldWithValue(spec, value);
    // Errors name the world file and the value set ("...: key 'facade_colour_spread' ...").
    v.world = sim::LoadWorldSpecFromString(
        v.world_yaml, spec.world.string() + " with " + spec.world_key + " = " + ShortestDouble(value) +
                          " (world_axis of " + spec.source_file.string() + ")");
    const fs::path dir = spec.output / "worlds" / v.label;
    v.sweep = variant_sweep(dir / "dataset", dir);
    variants.push_back(v);
  }
  return variants;
}

std::vector<ResultRow> CollectWorldRows(const SweepSpec& spec, const std::vector<WorldVariant>& variants) {
  std::vector<ResultRow> all;
  for (const WorldVariant& v : variants) {
    const fs::path db = v.sweep.output / "results.sqlite";
    if (!fs::exists(db))
      JANUS_INPUT_ERROR(db.string() << ": missing; the variant " << v.label << " of sweep '" << spec.name
                                    << "' has not finished (run `janus sweep` on it)");
    for (ResultRow r : ReadResultsDb(db)) {
      if (!spec.world_key.empty()) r.params[spec.world_key] = ShortestDouble(v.value);
      all.push_back(std::move(r));
    }
  }
  return all;
}

std::string WorldSweepSummary::BriefReport() const {
  std::ostringstream s;
  s << "world sweep: " << variants.size() << " world(s), " << datasets_generated << " dataset(s) generated";
  for (const SweepSummary& v : variants) s << "\n  " << v.BriefReport();
  if (!database.empty()) s << "\nresults " << database.string();
  if (!report.empty()) s << "\nreport " << report.string();
  return s.str();
}

WorldSweepSummary RunWorldSweep(const SweepSpec& spec, const RunOptions& options) {
  options.Check();
  if (options.shard_count != 1 || options.merge_only || options.no_merge)
    JANUS_INPUT_ERROR("sweep '" << spec.name << "' generates its data (world: " << spec.world.string()
                                << ") and runs in one process: no --shard, --merge or --no-merge (generate "
                                   "the datasets with `janus generate` and sweep each with 'dataset:')");
  CheckSweepOutput(spec);
  const std::vector<WorldVariant> variants = PlanWorldVariants(spec);  // Every world checked first.
  WorldSweepSummary summary;
  for (size_t i = 0; i < variants.size(); ++i) {
    const WorldVariant& v = variants[i];
    fs::create_directories(v.sweep.output);
    if (!v.label.empty()) WriteFileAtomic(v.sweep.output / "world.yaml", v.world_yaml);
    JANUS_LOG_INFO("sweep {}: world {}/{}{}", spec.name, i + 1, variants.size(),
                   v.label.empty() ? "" : " (" + spec.world_key + " = " + ShortestDouble(v.value) + ")");
    if (GenerateDatasetIfNeeded(v.world, v.sweep.dataset, spec.name + (v.label.empty() ? "" : "-" + v.label),
                                "janus sweep"))
      ++summary.datasets_generated;
    summary.variants.push_back(RunSweep(v.sweep, options));
  }
  if (spec.world_key.empty()) {
    summary.report = summary.variants.front().report;
    return summary;
  }
  std::vector<ResultRow> rows = CollectWorldRows(spec, variants);
  summary.database = spec.output / "results.sqlite";
  const std::map<std::string, std::string> meta = {{"sweep", spec.name},
                                                   {"world", fs::absolute(spec.world).string()},
                                                   {"world_axis.key", spec.world_key}};
  WriteResultsDb(summary.database, rows, meta);
  WriteResultsCsv(spec.output / "results.csv", rows);
  WriteFileAtomic(spec.output / "sweep.resolved.yaml", ResolvedSweepYaml(spec));
  if (options.report) summary.report = WriteWorldSweepReport(spec, variants, rows);
  return summary;
}

}  // namespace janus::experiments
