// Sweeps over a world parameter (experiments/world_sweep.h): one world YAML per value, its
// dataset generated once, the ordinary sweep on it, the rows merged with the key as a column.
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/io.h"
#include "experiments/results_db.h"
#include "experiments/sweep_spec.h"
#include "experiments/world_sweep.h"
#include "sim/world_options.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using testing_util::InputErrorOf;
using testing_util::RunJanus;
using testing_util::SourceDir;
using testing_util::TempDir;
using ::testing::HasSubstr;

// A sweep YAML over scenes/tiny.yaml with `axis` (a world_axis line, or "") and `extra`.
fs::path WriteWorldSweep(const fs::path& dir, const std::string& axis, const std::string& extra = "") {
  const fs::path path = dir / "sweep.yaml";
  std::ofstream(path) << "name: tinyworlds\n"
                      << "world: " << (SourceDir() / "scenes/tiny.yaml").string() << "\n"
                      << axis << "\n"
                      << "output: " << (dir / "out").string() << "\n"
                      << "reference: {traverse: forward_summer, camera: rear}\n"
                      << "queries:\n"
                      << "  - {traverse: backward_night, camera: front}\n"
                      << "features: {type: builtin, builtin: {channels: 32, working_width: 160}}\n"
                      << "vlad: {num_clusters: 8}\n"
                      << "top_n: 3\n"
                      << "methods: [seq2single, vlad_top1]\n"
                      << "depth_threshold_m: [5, 40]\n"
                      << "seq_len: [1, 3]\n"
                      << "radius_m: 10\n"
                      << "radii_m: [0, 10]\n"
                      << "qualitative: false\n"
                      << extra;
  return path;
}

TEST(WorldSweep, PlansOneWorldPerValueThatDiffersInThatKeyOnly) {
  TempDir dir;
  const SweepSpec spec = LoadSweepSpec(
      WriteWorldSweep(dir.path(), "world_axis: {key: density.facade_colour_spread, values: [0, 2.5]}"));
  EXPECT_EQ(spec.world_key, "density.facade_colour_spread");
  const auto variants = PlanWorldVariants(spec);
  ASSERT_EQ(variants.size(), 2u);
  const sim::WorldSpec original = sim::LoadWorldSpec(SourceDir() / "scenes/tiny.yaml");
  const double expected[] = {0, 2.5};
  const std::string labels[] = {"facade_colour_spread_0", "facade_colour_spread_2.5"};
  for (int i = 0; i < 2; ++i) {
    const WorldVariant& v = variants[i];
    EXPECT_EQ(v.label, labels[i]);
    EXPECT_EQ(v.value, expected[i]);
    const sim::WorldSpec& w = v.world;
    EXPECT_EQ(sim::LoadWorldSpecFromString(v.world_yaml, v.label).world.density.facade_colour_spread,
              expected[i]);
    EXPECT_EQ(w.world.density.facade_colour_spread, expected[i]);
    // The rest is the original world's (its seed, route, density and traverses).
    EXPECT_EQ(w.world.seed, original.world.seed);
    EXPECT_EQ(w.world.route.length_m, original.world.route.length_m);
    EXPECT_EQ(w.world.density.tree_spacing_m, original.world.density.tree_spacing_m);
    ASSERT_EQ(w.traverses.size(), original.traverses.size());
    for (size_t t = 0; t < w.traverses.size(); ++t) EXPECT_EQ(w.traverses[t].name, original.traverses[t].name);
    // Each variant is an ordinary sweep on its own dataset under <output>/worlds/<label>.
    EXPECT_TRUE(v.sweep.world.empty());
    EXPECT_EQ(v.sweep.output, dir.path() / "out" / "worlds" / labels[i]);
    EXPECT_EQ(v.sweep.dataset, dir.path() / "out" / "worlds" / labels[i] / "dataset");
    EXPECT_EQ(v.sweep.seq_len, spec.seq_len);
  }
  // Without world_axis: the one world, its dataset in <output>/dataset.
  const auto one = PlanWorldVariants(LoadSweepSpec(WriteWorldSweep(dir.path(), "")));
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].sweep.dataset, dir.path() / "out" / "dataset");
  EXPECT_EQ(one[0].sweep.output, dir.path() / "out");
  EXPECT_FALSE(fs::exists(dir.path() / "out")) << "planning writes nothing";
}

TEST(WorldSweep, RefusesBadAxesNamingTheFileTheKeyAndTheConstraint) {
  TempDir dir;
  auto error_of = [&](const std::string& axis, const std::string& extra = "") {
    const fs::path path = WriteWorldSweep(dir.path(), axis, extra);
    return InputErrorOf([&] { (void)PlanWorldVariants(LoadSweepSpec(path)); }, "no error");
  };
  std::string e = error_of("world_axis: {key: density.facade_colour_sprad, values: [1]}");
  EXPECT_THAT(e, HasSubstr("tiny.yaml"));
  EXPECT_THAT(e, HasSubstr("density.facade_colour_sprad"));
  EXPECT_THAT(e, HasSubstr("unknown key"));
  e = error_of("world_axis: {key: density.facade_colour_spread, values: [1, 9]}");
  EXPECT_THAT(e, HasSubstr("facade_colour_spread = 9"));
  EXPECT_THAT(e, HasSubstr("facade_colour_spread <= 8"));
  e = error_of("world_axis: {key: density.facade_colour_spread, values: [2, 2]}");
  EXPECT_THAT(e, HasSubstr("world_values"));
  EXPECT_THAT(e, HasSubstr("each value once"));
  e = error_of("world_axis: {key: density.facade_colour_spread, values: []}");
  EXPECT_THAT(e, HasSubstr("at least one value"));
  e = error_of("world_axis: {key: ../density, values: [1]}");
  EXPECT_THAT(e, HasSubstr("world_key"));
  e = error_of("world_axis: {key: route, values: [1]}");  // A map of the world, not a number.
  EXPECT_THAT(e, HasSubstr("key 'route': expected a mapping"));
  e = error_of("world_axis: {key: route.length_m.x, values: [1]}");  // Through a number.
  EXPECT_THAT(e, HasSubstr("'length_m' of"));
  EXPECT_THAT(e, HasSubstr("is not a map"));
  e = error_of("", "dataset: " + dir.path().string() + "\n");
  EXPECT_THAT(e, HasSubstr("not both"));
  // world_axis needs world.
  const fs::path path = dir.path() / "axis_only.yaml";
  std::ofstream(path) << "name: x\ndataset: " << dir.path().string()
                      << "\nworld_axis: {key: seed, values: [1]}\nqueries: [{traverse: a, camera: front}]\n";
  EXPECT_THAT(InputErrorOf([&] { (void)LoadSweepSpec(path); }, "no error"), HasSubstr("needs 'world'"));
  // A world file that is not there, with and without an axis.
  for (const std::string& axis : {std::string("world_axis: {key: seed, values: [1]}\n"), std::string()}) {
    const fs::path missing = dir.path() / "missing.yaml";
    std::ofstream(missing) << "name: x\nworld: " << (dir.path() / "nowhere.yaml").string() << "\n"
                           << axis << "queries: [{traverse: a, camera: front}]\n";
    EXPECT_THAT(InputErrorOf([&] { (void)PlanWorldVariants(LoadSweepSpec(missing)); }, "no error"),
                HasSubstr("nowhere.yaml"));
  }
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
  // One process only: shards would each generate the same datasets.
  const auto spec = LoadSweepSpec(WriteWorldSweep(dir.path(), "world_axis: {key: seed, values: [1, 2]}"));
  RunOptions shard;
  shard.shard_count = 2;
  EXPECT_THAT(InputErrorOf([&] { (void)RunWorldSweep(spec, shard); }, "no error"), HasSubstr("--shard"));
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
}

std::string Get(const std::map<std::string, std::string>& p, const std::string& k) {
  const auto it = p.find(k);
  return it == p.end() ? "" : it->second;
}

// End to end through the CLI: both worlds rendered (the spread changes the facades'
// colours and nothing else, so the depth maps are byte-identical and the images are not),
// each swept, the rows merged under the key; run again, nothing is regenerated and the
// merged results are byte-identical.
TEST(WorldSweep, RunsOneSweepPerWorldAndMergesThemWithTheKeyAsAColumn) {
  TempDir dir;
  const fs::path yaml =
      WriteWorldSweep(dir.path(), "world_axis: {key: density.facade_colour_spread, values: [0, 3]}");
  const auto r = RunJanus("-q sweep " + yaml.string() + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("2 world(s), 2 dataset(s) generated"));
  const fs::path out = dir.path() / "out";
  const fs::path a = out / "worlds/facade_colour_spread_0", b = out / "worlds/facade_colour_spread_3";
  const std::string depth = "backward_night/front/depth/000004.exr", rgb = "backward_night/front/rgb/000004.png";
  ASSERT_TRUE(fs::exists(a / "dataset" / depth));
  EXPECT_EQ(ReadFile(a / "dataset" / depth), ReadFile(b / "dataset" / depth));
  EXPECT_NE(ReadFile(a / "dataset" / rgb), ReadFile(b / "dataset" / rgb));
  EXPECT_THAT(ReadFile(b / "world.yaml"), HasSubstr("facade_colour_spread: 3"));

  const auto merged = ReadResultsDb(out / "results.sqlite");
  std::map<std::string, size_t> per_value;
  std::set<std::string> chance_values;
  for (const ResultRow& row : merged) {
    ++per_value[Get(row.params, "density.facade_colour_spread")];
    if (Get(row.params, "method") == "chance" && row.metric == "recall@10m") {
      chance_values.insert(Get(row.params, "density.facade_colour_spread"));
      EXPECT_GT(row.value, 0);
      EXPECT_LT(row.value, 1);
    }
  }
  // Every merged row carries its value, and each value holds exactly its own sweep's rows.
  ASSERT_EQ(per_value.size(), 2u);
  EXPECT_EQ(per_value["0"], ReadResultsDb(a / "results.sqlite").size());
  EXPECT_EQ(per_value["3"], ReadResultsDb(b / "results.sqlite").size());
  EXPECT_EQ(chance_values, (std::set<std::string>{"0", "3"}));
  EXPECT_TRUE(fs::exists(out / "index.html"));
  EXPECT_TRUE(fs::exists(out / "figures/recall_vs_density.facade_colour_spread_backward_night_front.png"));
  const std::string html = ReadFile(out / "index.html");
  EXPECT_THAT(html, HasSubstr("chance (random reference frame)"));
  // Each measured recall of the per-value table stands beside its Wilson interval; chance,
  // an expectation, beside none.
  EXPECT_TRUE(std::regex_search(html, std::regex(R"(</td><td>[01]\.[0-9]{3}</td><td>\[[01]\.[0-9]{3}, [01]\.[0-9]{3}\]</td>)")))
      << html;
  EXPECT_TRUE(std::regex_search(html, std::regex(R"(<td>chance \(random reference frame\)</td><td>[01]\.[0-9]{3}</td><td>-</td>)")))
      << html;
  // The resolved YAML reads back into the same world sweep.
  const SweepSpec back = LoadSweepSpec(out / "sweep.resolved.yaml");
  EXPECT_EQ(back.world, SourceDir() / "scenes/tiny.yaml");
  EXPECT_EQ(back.world_key, "density.facade_colour_spread");
  EXPECT_EQ(back.world_values, (std::vector<double>{0, 3}));
  EXPECT_TRUE(back.dataset.empty());

  const std::string first = ReadFile(out / "results.sqlite");
  const auto again = RunJanus("-q sweep " + yaml.string() + " --threads 1");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr("0 dataset(s) generated"));
  EXPECT_EQ(ReadFile(out / "results.sqlite"), first);
}

}  // namespace
}  // namespace janus::experiments
