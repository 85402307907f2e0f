// The paper job's presets and world (experiments/paper.h), directly: each preset is the
// sweep the docs describe (docs/experiments.md), the paper world holds the traverses the
// presets name, and a bad preset or scale is an InputError naming it.
#include "experiments/paper.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "core/error.h"
#include "experiments/sweep_spec.h"
#include "matcher/learned_features.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

const std::vector<int> kSeqLens = {1, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24};

std::vector<std::string> QueryTraverses(const SweepSpec& s) {
  std::vector<std::string> q;
  for (const auto& t : s.queries) q.push_back(t.traverse);
  return q;
}

std::vector<double> DGrid() {
  std::vector<double> d;
  for (int v = 5; v <= 100; v += 5) d.push_back(v);
  return d;
}

TEST(PaperPresets, TheSevenInReportOrder) {
  EXPECT_THAT(PaperPresetNames(),
              ElementsAre("compare", "grid-similar", "grid-different", "camera-speed",
                          "depth-quality", "depth-noise", "appearance-change"));
}

TEST(PaperPresets, EachIsTheSweepTheDocsDescribe) {
  const fs::path ds = "/data/paper", out = "/out";
  for (const auto& name : PaperPresetNames()) {
    SCOPED_TRACE(name);
    const SweepSpec s = PaperPreset(name, ds, out, 3);
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.dataset, ds);
    EXPECT_EQ(s.output, out / name);
    EXPECT_EQ(s.threads, 3);
    // Opposing viewpoints: the rear camera of the reference against front cameras.
    EXPECT_EQ(s.reference.traverse, "reference");
    EXPECT_EQ(s.reference.camera, "rear");
    for (const auto& q : s.queries) EXPECT_EQ(q.camera, "front") << q.traverse;
    EXPECT_EQ(s.top_n, 20);
    EXPECT_EQ(s.radius_m, 30);
    // The queries look where the reference's frame numbers grow (PaperWorld test below).
    EXPECT_EQ(s.sequence_anchor, SequenceAnchor::kStart);
    EXPECT_FALSE(s.depth_sources.empty());
    // The global term with learned features only (chosen for the learned head's descriptors);
    // builtin features keep the paper's score.
    EXPECT_EQ(s.global_weight, 0);
    EXPECT_EQ(PaperPreset(name, ds, out, 3, PaperFeatures(PaperOptions{})).global_weight, 2);
  }
  const SweepSpec compare = PaperPreset("compare", ds, out, 0);
  EXPECT_THAT(QueryTraverses(compare),
              ElementsAre("query_autumn", "query_summer", "query_winter", "query_night"));
  EXPECT_THAT(compare.methods, ElementsAre("vlad_top1", "lostx", "lostx_no_layout", "seq2single"));
  EXPECT_THAT(compare.depth_threshold_m, ElementsAre(10, 50));
  EXPECT_THAT(compare.seq_len, ElementsAre(1, 12));

  for (const char* grid : {"grid-similar", "grid-different"}) {
    const SweepSpec g = PaperPreset(grid, ds, out, 0);
    EXPECT_EQ(g.depth_threshold_m, DGrid()) << grid;
    EXPECT_EQ(g.seq_len, kSeqLens) << grid;
    EXPECT_THAT(g.methods, ElementsAre("seq2single")) << grid;
  }
  EXPECT_THAT(QueryTraverses(PaperPreset("grid-similar", ds, out, 0)),
              ElementsAre("query_autumn", "query_summer"));
  EXPECT_THAT(QueryTraverses(PaperPreset("grid-different", ds, out, 0)),
              ElementsAre("query_winter", "query_night"));
  EXPECT_THAT(PaperPreset("camera-speed", ds, out, 0).frame_skip, ElementsAre(1, 2, 4));

  const SweepSpec dq = PaperPreset("depth-quality", ds, out, 0);
  std::vector<std::string> sources;
  for (const auto& d : dq.depth_sources) sources.push_back(d.name + ":" + d.options.type);
  EXPECT_THAT(sources, ElementsAre("gt:gt", "learned-monocular:learned", "stereo:stereo",
                                   "monocular-like:noisy"));

  const SweepSpec noise = PaperPreset("depth-noise", ds, out, 0);
  std::vector<double> severities;
  for (const auto& d : noise.depth_sources) {
    EXPECT_EQ(d.options.type, "noisy");
    EXPECT_EQ(d.noise_model, "multiplicative_gaussian");
    severities.push_back(d.noise_severity);
  }
  EXPECT_THAT(severities, ElementsAre(0.0, 0.05, 0.1, 0.2, 0.3, 0.5));

  const SweepSpec alpha = PaperPreset("appearance-change", ds, out, 0);
  EXPECT_THAT(QueryTraverses(alpha),
              ElementsAre("query_autumn", "alpha_night_025", "alpha_night_050", "alpha_night_075",
                          "query_night", "alpha_winter_025", "alpha_winter_050",
                          "alpha_winter_075", "query_winter"));
}

// scenes/sweeps/validate-model.yaml judges models on the validation world with the grid presets'
// own measure: the same d and l grid, top-N, anchor, radius and depth, a world no evaluation
// or training uses, and the committed model. If a preset changes, this sweep must follow.
TEST(PaperPresets, TheValidationSweepUsesTheGridPresetsMeasure) {
  const fs::path root = testing_util::SourceDir();
  struct InDirectory {  // Its relative paths resolve against the current directory.
    explicit InDirectory(const fs::path& dir) : before(fs::current_path()) { fs::current_path(dir); }
    ~InDirectory() { fs::current_path(before); }
    fs::path before;
  };
  const SweepSpec v = [&] {
    InDirectory in_root(root);
    return LoadSweepSpec("scenes/sweeps/validate-model.yaml");
  }();
  const SweepSpec g = PaperPreset("grid-similar", "/data/paper", "/out", 0);
  EXPECT_EQ(v.depth_threshold_m, g.depth_threshold_m);
  EXPECT_EQ(v.seq_len, g.seq_len);
  EXPECT_EQ(v.top_n, g.top_n);
  EXPECT_EQ(v.sequence_anchor, g.sequence_anchor);
  EXPECT_EQ(v.radius_m, g.radius_m);
  EXPECT_EQ(v.frame_skip, g.frame_skip);
  ASSERT_EQ(v.depth_sources.size(), 1u);
  EXPECT_EQ(v.depth_sources[0].options.type, g.depth_sources[0].options.type);
  EXPECT_EQ(v.reference.camera, "rear");
  for (const auto& q : v.queries) EXPECT_EQ(q.camera, "front") << q.traverse;
  EXPECT_EQ(v.world.filename(), "val_long.yaml");
  const FeatureExtractorOptions paper = PaperFeatures(PaperOptions{});
  ASSERT_EQ(v.features.type, paper.type);
  // The paper job's seq2single, global term included (its learned features set it).
  EXPECT_EQ(v.global_weight, PaperPreset("grid-similar", "/data/paper", "/out", 0, paper).global_weight);
  EXPECT_GT(v.global_weight, 0);
  const std::string model = v.features.Backend<LearnedFeatureOptions>().ResolvedModel();
  const std::string paper_model = paper.Backend<LearnedFeatureOptions>().ResolvedModel();
  EXPECT_TRUE(fs::equivalent(fs::absolute(root / model), fs::absolute(root / paper_model)))
      << model << " against the paper job's " << paper_model;
}

TEST(PaperPresets, UnknownPresetOrScaleIsAnInputErrorNamingIt) {
  try {
    PaperPreset("grid-similr", "/d", "/o", 0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("grid-similr"));
  }
  PaperOptions o;
  o.presets = {"compare", "nope"};
  EXPECT_THROW(o.Check(), InputError);
  o.presets = {};
  o.scale = "huge";
  EXPECT_THROW(o.Check(), InputError);
  // Every scale the option names is a shipped world the paper job builds its world from.
  o.scenes_dir = testing_util::SourceDir() / "scenes";
  for (const char* scale : {"tiny", "default", "full", "heldout", "heldout2", "heldout3"}) {
    o.scale = scale;
    EXPECT_NO_THROW(o.Check()) << scale;
    EXPECT_GE(PaperWorld(o).traverses.size(), 5u) << scale;
  }
}

// The paper run at a glance from hand-made rows: night's global top-1 (0.333 of 201 within
// 60 m: Wilson [0.272, 0.401] by hand; 0.244 within 30 m), the grid's best seq2single cell
// (d 50, l 12: 0.328; l 1 at d 50: 0.234), their difference +0.084, chance; a query the grids
// do not hold gets "-"; without a global top-1 there is no table.
TEST(PaperSummaryTable, EachConditionsGlobalTop1BestCellMarginAndChance) {
  auto row = [](const std::string& q, std::map<std::string, std::string> params, const std::string& metric,
                double v) {
    params["query_traverse"] = q;
    params["query_camera"] = "front";
    return ResultRow{params, metric, v};
  };
  std::vector<ResultRow> compare;
  for (const std::string q : {"query_night", "query_summer"}) {
    compare.push_back(row(q, {{"method", "vlad_top1"}}, "recall@60m", q == "query_night" ? 0.333 : 0.6));
    compare.push_back(row(q, {{"method", "vlad_top1"}}, "recall@30m", 0.244));
    compare.push_back(row(q, {{"method", "vlad_top1"}}, "queries", 201));
    compare.push_back(row(q, {{"method", "chance"}}, "recall@30m", 0.073));
    compare.push_back(row(q, {{"method", "chance"}}, "recall@60m", 0.143));
  }
  std::vector<ResultRow> grids;
  for (const char* d : {"10", "50"})
    for (const char* l : {"1", "12"}) {
      const double v = std::string(d) == "50" ? (std::string(l) == "12" ? 0.328 : 0.234) : 0.2;
      grids.push_back(row("query_night", {{"method", "seq2single"}, {"depth_source", "gt"}, {"d", d}, {"l", l}, {"skip", "1"}},
                          "recall@30m", v));
      grids.push_back(row("query_night", {{"method", "seq2single"}, {"depth_source", "gt"}, {"d", d}, {"l", l}, {"skip", "1"}},
                          "recall@10m", 0.9));  // Another radius: never the best cell.
    }
  const auto table = PaperSummaryTable(compare, grids);
  ASSERT_EQ(table.size(), 3u);
  EXPECT_EQ(table[0].size(), 9u);
  EXPECT_THAT(table[1], ElementsAre("query_night", "0.073 / 0.143", "0.333", "[0.272, 0.401]", "0.244", "0.328",
                                    "d=50 l=12 (gt, skip 1)", "+0.084", "0.328 / 0.234"));
  EXPECT_THAT(table[2], ElementsAre("query_summer", "0.073 / 0.143", "0.600", "[0.531, 0.665]", "0.244", "-", "-",
                                    "-", "-"));
  EXPECT_TRUE(PaperSummaryTable({}, grids).empty());
}

// Every traverse a preset queries exists in the paper world, forward, front camera; the
// interpolations say what they interpolate (traverse.yaml's condition_from / to / alpha).
TEST(PaperWorld, HoldsEveryTraverseThePresetsName) {
  PaperOptions o;
  o.scale = "tiny";
  o.scenes_dir = testing_util::SourceDir() / "scenes";
  const sim::WorldSpec w = PaperWorld(o);
  std::map<std::string, const sim::TraverseOptions*> by_name;
  for (const auto& t : w.traverses) by_name[t.name] = &t;
  ASSERT_TRUE(by_name.count("reference"));
  EXPECT_THAT(by_name["reference"]->cameras, ElementsAre("rear", "rear_right"));
  EXPECT_EQ(by_name["reference"]->condition.preset, "overcast_autumn");
  EXPECT_EQ(by_name["reference"]->scene_change_fraction, 0.0);
  // Driven the queries' way: their front cameras face the reference's later frames (the
  // presets' sequence_anchor start).
  EXPECT_EQ(by_name["reference"]->direction, "forward");
  for (const auto& name : PaperPresetNames())
    for (const auto& q : PaperPreset(name, "/d", "/o", 0).queries) {
      ASSERT_TRUE(by_name.count(q.traverse)) << name << ": " << q.traverse;
      const sim::TraverseOptions& t = *by_name[q.traverse];
      EXPECT_EQ(t.direction, "forward") << q.traverse;
      EXPECT_THAT(t.cameras, ElementsAre("front")) << q.traverse;
      EXPECT_EQ(t.scene_change_fraction, 0.3) << q.traverse;
    }
  const sim::TraverseOptions& half = *by_name.at("alpha_winter_050");
  EXPECT_EQ(half.condition.from, "overcast_autumn");
  EXPECT_EQ(half.condition.to, "dawn_winter");
  EXPECT_EQ(half.condition.alpha, 0.5);
  EXPECT_EQ(by_name.at("alpha_night_075")->condition.to, "night_autumn");
  EXPECT_EQ(by_name.at("alpha_night_075")->condition.alpha, 0.75);
}

}  // namespace
}  // namespace janus::experiments
