// The sweep runner end to end on a tiny rendered dataset: every cell against a direct
// computation, resume after a kill, shards, and bad sweep YAML.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "analysis/ground_truth.h"
#include "analysis/metrics.h"
#include "core/dataset.h"
#include "core/io.h"
#include "experiments/cache.h"
#include "experiments/figures.h"
#include "experiments/paper.h"
#include "experiments/results_db.h"
#include "experiments/runner.h"
#include "experiments/stages.h"
#include "experiments/sweep_spec.h"
#include "matcher/builtin_features.h"
#include "matcher/dnn_features.h"
#include "matcher/feature_store.h"
#include "matcher/keypoints.h"
#include "matcher/place_matcher.h"
#include "matcher/retrieval.h"
#include "matcher/seq2single.h"
#include "tests/experiments/tiny_sweep.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using testing_util::RunJanus;
using testing_util::TempDir;

// One rendered tiny dataset shared by every test of this file.
class SweepTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    testing_util::GenerateTinyDataset(dir_->path() / "data");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path Data() { return dir_->path() / "data"; }

  // The sweep YAML of these tests, written into `folder`.
  static fs::path WriteSpec(const fs::path& folder, const std::string& output) {
    const fs::path p = folder / "sweep.yaml";
    testing_util::WriteTinySweep(p, Data(), output, "threads: 2\n");
    return p;
  }

  static TempDir* dir_;
};
TempDir* SweepTest::dir_ = nullptr;

std::string DbText(const fs::path& output) {
  return RowsToText(ReadResultsDb(output / "results.sqlite"));
}

TEST_F(SweepTest, EveryCellEqualsADirectComputation) {
  TempDir tmp;
  const SweepSpec spec = LoadSweepSpec(WriteSpec(tmp.path(), (tmp.path() / "out").string()));
  RunOptions run;
  run.report = false;
  const SweepSummary summary = RunSweep(spec, run);
  EXPECT_EQ(summary.units_total, 4);
  EXPECT_EQ(summary.units_run, 4);
  EXPECT_EQ(summary.cells, 2 * 2 * 3 * 3 * 2);
  const auto rows = ReadResultsDb(summary.database);

  // Direct path: the PlaceMatcher form of seq2single (Score per candidate), not the grid.
  const Dataset dataset = Dataset::Open(Data());
  auto extractor = FeatureExtractor::Create(spec.features);
  auto load = [&](const TraverseCamera& tc) {
    auto store = FeatureStore::Open(ExtractTraverse(dataset, tc.traverse, tc.camera, *extractor,
                                                    DefaultFeatureStoreRoot(dataset)));
    return store;
  };
  auto ref_store = load(spec.reference);
  MatchTraverse ref;
  for (int f = 0; f < ref_store->num_frames(); ++f) ref.tensors.push_back(ref_store->Frame(f));
  ComputeAllKeypoints(&ref, 1);
  const MountedCamera calib = dataset.ReadCalib("forward_summer", "rear");
  for (int f = 0; f < ref.num_frames(); ++f)
    ref.keypoint_depth_m.push_back(KeypointDepths(ref.keypoints[f],
                                                  dataset.ReadDepth("forward_summer", "rear", f),
                                                  {}, "ref", {calib.camera.width, calib.camera.height}));
  const Vlad vlad = Vlad::Train(ref.tensors, spec.vlad);
  const GlobalDescriptors ref_global = EncodeAll(vlad, ref.tensors);
  int checked = 0;
  for (const auto& qtc : spec.queries) {
    auto qstore = load(qtc);
    MatchTraverse query;
    for (int f = 0; f < qstore->num_frames(); ++f) query.tensors.push_back(qstore->Frame(f));
    ComputeAllKeypoints(&query, 1);
    RetrievalOptions ro;
    ro.top_n = 3;
    const Retrieval retrieval = RetrieveTopN(ref_global, EncodeAll(vlad, query.tensors), ro);
    const GroundTruth gt = GroundTruthFromDataset(dataset, "forward_summer", qtc.traverse);
    MatchContext context{&ref, &query, &retrieval};
    for (double d : spec.depth_threshold_m)
      for (int l : spec.seq_len)
        for (int s : spec.frame_skip) {
          Seq2SingleOptions o;
          o.depth_threshold_m = d;
          o.seq_len = l;
          o.frame_skip = s;
          o.threads = 1;
          Seq2SingleMatcher matcher(o);
          matcher.Prepare(context);
          std::vector<QueryMatch> matches;
          for (const auto& r : MatchAll(matcher, context, 1)) {
            QueryMatch m;
            m.query = r.query;
            m.match = r.match;
            m.score = r.score;
            m.candidates = r.candidates;
            matches.push_back(m);
          }
          EvaluationOptions eo;
          eo.max_radius_m = 25;
          const Metrics metrics = Evaluate(matches, gt, eo);
          for (double radius : spec.radii_m) {
            char dbuf[16];
            std::snprintf(dbuf, sizeof(dbuf), "%g", d);
            const std::string metric = "recall@" + std::to_string(static_cast<int>(radius)) + "m";
            bool found = false;
            for (const auto& row : rows) {
              if (row.metric != metric || row.params.at("method") != "seq2single") continue;
              if (row.params.at("query_traverse") != qtc.traverse) continue;
              if (row.params.at("depth_source") != "gt") continue;
              if (row.params.at("d") != dbuf || row.params.at("l") != std::to_string(l) ||
                  row.params.at("skip") != std::to_string(s))
                continue;
              found = true;
              EXPECT_NEAR(row.value, metrics.recall_at(radius), 1e-12)
                  << qtc.traverse << " d=" << d << " l=" << l << " s=" << s << " r=" << radius;
              ++checked;
            }
            EXPECT_TRUE(found) << metric << " d=" << d << " l=" << l << " s=" << s;
          }
        }
  }
  EXPECT_EQ(checked, 2 * 3 * 3 * 2 * 3);
  // The depth filter matters on this data: some cell differs from another.
  std::set<double> values;
  for (const auto& row : rows)
    if (row.metric == "recall@25m" && row.params.at("method") == "seq2single") values.insert(row.value);
  EXPECT_GT(values.size(), 1u);
  // The spec names the old "netvlad_top1": its rows are stored under the honest name, with the
  // retrieval's recall@N.
  int vlad_rows = 0, recall_at_1 = 0;
  for (const auto& row : rows) {
    EXPECT_NE(row.params.at("method"), "netvlad_top1");
    if (row.params.at("method") != "vlad_top1") continue;
    ++vlad_rows;
    recall_at_1 += row.metric == "recall@1";
  }
  EXPECT_GT(vlad_rows, 0);
  EXPECT_EQ(recall_at_1, 2);  // one per query traverse
}

TEST_F(SweepTest, ResumeAfterKillGivesIdenticalResults) {
  TempDir tmp;
  const fs::path spec_a = WriteSpec(tmp.path() / "a", (tmp.path() / "a/out").string());
  const fs::path spec_b = WriteSpec(tmp.path() / "b", (tmp.path() / "b/out").string());
  ASSERT_EQ(RunJanus("-q sweep --no-report " + spec_a.string()).exit_code, 0);

  // Kill a run (SIGKILL) part-way, then restart it.
  const std::string cmd = testing_util::JanusBinary() + " -q sweep --no-report " + spec_b.string();
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", ("exec " + cmd + " >/dev/null 2>&1").c_str(), nullptr);
    _exit(127);
  }
  usleep(1500 * 1000);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  // Also simulate a kill between units: drop one finished unit file, leave a stray temp file.
  if (fs::exists(tmp.path() / "b/out/units")) {
    for (const auto& e : fs::directory_iterator(tmp.path() / "b/out/units")) {
      fs::remove(e.path());
      break;
    }
  }
  fs::create_directories(tmp.path() / "b/out/units");
  WriteFileAtomic(tmp.path() / "b/out/units/.junk.rows.tmp.1.0.rows", "janus-unit partial");
  ASSERT_EQ(RunJanus("-q sweep --no-report " + spec_b.string()).exit_code, 0);
  EXPECT_EQ(DbText(tmp.path() / "a/out"), DbText(tmp.path() / "b/out"));
  EXPECT_EQ(ReadFile(tmp.path() / "a/out/results.sqlite"), ReadFile(tmp.path() / "b/out/results.sqlite"));
  EXPECT_EQ(ReadFile(tmp.path() / "a/out/results.csv"), ReadFile(tmp.path() / "b/out/results.csv"));
}

TEST_F(SweepTest, ShardsMergeToTheResultsOfOneRun) {
  TempDir tmp;
  const fs::path one = WriteSpec(tmp.path() / "one", (tmp.path() / "one/out").string());
  const fs::path sh = WriteSpec(tmp.path() / "sh", (tmp.path() / "sh/out").string());
  ASSERT_EQ(RunJanus("-q sweep --no-report --threads 1 " + one.string()).exit_code, 0);
  // Merging before every shard finished fails loudly.
  ASSERT_EQ(RunJanus("-q sweep --no-report --shard 0/3 " + sh.string()).exit_code, 0);
  const auto early = RunJanus("-q sweep --merge --no-report " + sh.string());
  EXPECT_EQ(early.exit_code, 1);
  EXPECT_THAT(early.err, ::testing::HasSubstr("incomplete"));
  EXPECT_FALSE(fs::exists(tmp.path() / "sh/out/results.sqlite"));
  ASSERT_EQ(RunJanus("-q sweep --no-report --shard 2/3 " + sh.string()).exit_code, 0);
  ASSERT_EQ(RunJanus("-q sweep --no-report --shard 1/3 " + sh.string()).exit_code, 0);
  ASSERT_EQ(RunJanus("-q sweep --merge --no-report " + sh.string()).exit_code, 0);
  EXPECT_EQ(ReadFile(tmp.path() / "one/out/results.sqlite"), ReadFile(tmp.path() / "sh/out/results.sqlite"));
}

// A sequence matcher other than seq2single (seq2single+layout) is built per grid cell through
// the registry: one row per (query, depth source, d, l, skip), its own scores.
TEST_F(SweepTest, OtherSequenceMatchersAreEvaluatedPerCell) {
  TempDir tmp;
  const fs::path spec = WriteSpec(tmp.path(), (tmp.path() / "out").string());
  std::string yaml = ReadFile(spec);
  const std::string methods = "methods: [seq2single, netvlad_top1]";
  ASSERT_NE(yaml.find(methods), std::string::npos);
  yaml.replace(yaml.find(methods), methods.size(), "methods: [seq2single+layout, seq2single]");
  WriteFileAtomic(spec, yaml);
  const auto r = RunJanus("-q sweep " + spec.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::map<std::string, double> layout, plain;
  for (const ResultRow& row : ReadResultsDb(tmp.path() / "out/results.sqlite")) {
    if (row.metric != "recall@10m") continue;
    const auto& p = row.params;
    const auto method = p.find("method");
    if (method == p.end() || !p.count("d")) continue;
    const std::string cell = p.at("query_traverse") + "/" + p.at("depth_source") + "/d" + p.at("d") +
                             "/l" + p.at("l") + "/s" + p.at("skip");
    if (method->second == "seq2single+layout") layout[cell] = row.value;
    if (method->second == "seq2single") plain[cell] = row.value;
  }
  EXPECT_EQ(layout.size(), 2u * 2 * 3 * 3 * 2);  // queries x sources x d x l x skip
  EXPECT_EQ(plain.size(), layout.size());
  int differ = 0;
  for (const auto& [cell, v] : layout) {
    EXPECT_GE(v, 0.0) << cell;
    EXPECT_LE(v, 1.0) << cell;
    differ += plain.count(cell) && plain.at(cell) != v;
  }
  EXPECT_GT(differ, 0) << "the layout check changed no cell: it was not evaluated";
}

using ResultParams = decltype(ResultRow{}.params);

// Runs the tiny sweep over `data` (threads 2, no qualitative figures, then `extra`) into
// `dir`/out and returns seq2single's recall@10m per cell, "query/source/d/l/skip"; `check`
// sees the parameters of every such row.
std::map<std::string, double> TinySeq2SingleCells(const fs::path& dir, const fs::path& data,
                                                  const std::string& extra,
                                                  const std::function<void(const ResultParams&)>& check) {
  const fs::path spec = dir / "sweep.yaml";
  testing_util::WriteTinySweep(spec, data, (dir / "out").string(), "threads: 2\nqualitative: false\n" + extra);
  const auto r = RunJanus("-q sweep " + spec.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::map<std::string, double> cells;
  for (const ResultRow& row : ReadResultsDb(dir / "out/results.sqlite")) {
    const auto& p = row.params;
    if (p.at("method") != "seq2single" || row.metric != "recall@10m") continue;
    check(p);
    cells[p.at("query_traverse") + "/" + p.at("depth_source") + "/d" + p.at("d") + "/l" + p.at("l") + "/s" +
          p.at("skip")] = row.value;
  }
  return cells;
}

// sequence_anchor: start is its own set of cells: its rows say anchor=start (the default's
// say nothing), its distances are another stage-cache entry than the centred windows' of the
// same dataset, and it gives other decisions; the resolved YAML keeps it.
TEST_F(SweepTest, SequenceAnchorStartIsItsOwnSetOfCells) {
  TempDir tmp;
  const auto run = [&](const std::string& name, const std::string& extra) {
    return TinySeq2SingleCells(tmp.path() / name, Data(), extra, [&](const ResultParams& p) {
      EXPECT_EQ(p.count("anchor") ? p.at("anchor") : "", extra.empty() ? "" : "start");
    });
  };
  const auto centre = run("centre", "");
  const auto start = run("start", "sequence_anchor: start\n");
  ASSERT_EQ(centre.size(), 2u * 2 * 3 * 3 * 2);
  ASSERT_EQ(start.size(), centre.size());
  int differ = 0;
  for (const auto& [cell, v] : start) differ += centre.at(cell) != v;
  EXPECT_GT(differ, 0) << "the anchor changed no cell";
  // l = 1 is one frame whatever the anchor.
  for (const auto& [cell, v] : start)
    if (cell.find("/l1/") != std::string::npos) EXPECT_EQ(centre.at(cell), v) << cell;
  EXPECT_THAT(ReadFile(tmp.path() / "start/out/sweep.resolved.yaml"),
              ::testing::HasSubstr("sequence_anchor: start"));
}

// global_weight: seq2single's global term. Its rows say g=2 (the default's say nothing), it
// moves some decisions, it reads the same cached keypoint distances as g = 0 (the term is
// added after the cache), and the resolved YAML keeps it.
TEST_F(SweepTest, GlobalWeightIsItsOwnSetOfCellsOnTheSameDistances) {
  TempDir tmp;
  const auto dist_entries = [&] {
    int n = 0;
    const fs::path dir = Data() / "cache/stages/dist";
    if (fs::exists(dir))
      for (const auto& e : fs::directory_iterator(dir)) n += e.is_directory();
    return n;
  };
  const auto run = [&](const std::string& name, const std::string& extra) {
    return TinySeq2SingleCells(tmp.path() / name, Data(), "sequence_anchor: start\n" + extra,
                               [&](const ResultParams& p) {
                                 EXPECT_EQ(p.count("g") ? p.at("g") : "", extra.empty() ? "" : "2");
                               });
  };
  const auto plain = run("plain", "");
  const int entries = dist_entries();
  const auto global = run("global", "global_weight: 2\n");
  EXPECT_EQ(dist_entries(), entries) << "the global term made distances of its own";
  ASSERT_EQ(plain.size(), 2u * 2 * 3 * 3 * 2);
  ASSERT_EQ(global.size(), plain.size());
  int differ = 0;
  for (const auto& [cell, v] : global) {
    EXPECT_GE(v, 0.0) << cell;
    EXPECT_LE(v, 1.0) << cell;
    differ += plain.at(cell) != v;
  }
  EXPECT_GT(differ, 0) << "the global term changed no cell";
  EXPECT_THAT(ReadFile(tmp.path() / "global/out/sweep.resolved.yaml"), ::testing::HasSubstr("global_weight: 2"));
}

TEST_F(SweepTest, ReportHasEveryFigureKind) {
  TempDir tmp;
  const fs::path spec = WriteSpec(tmp.path(), (tmp.path() / "out").string());
  ASSERT_EQ(RunJanus("-q sweep " + spec.string()).exit_code, 0);
  const std::string html = ReadFile(tmp.path() / "out/index.html");
  EXPECT_THAT(html, ::testing::HasSubstr("figures/recall_radius_backward_night_front.png"));
  EXPECT_THAT(html, ::testing::HasSubstr("figures/grid_backward_night_gt_skip2_heat.png"));
  EXPECT_THAT(html, ::testing::HasSubstr("Resolved configuration"));
  EXPECT_TRUE(fs::exists(tmp.path() / "out/figures/grid_forward_summer_noisy_skip1_surface.svg"));
  // The resolved configuration written beside the results is a sweep YAML of its own:
  // `janus report` reads it back and writes the same report (but for the stage timings of
  // the run, which a report alone has none of).
  auto without_timings = [](const std::string& html) {
    const size_t a = html.find("<h2>Stage timings"), b = html.find("<h2>Resolved configuration");
    return a == std::string::npos || b == std::string::npos ? html : html.substr(0, a) + html.substr(b);
  };
  const std::string first = ReadFile(tmp.path() / "out/index.html");
  fs::remove(tmp.path() / "out/index.html");
  const auto report = RunJanus("-q report " + (tmp.path() / "out/sweep.resolved.yaml").string());
  ASSERT_EQ(report.exit_code, 0) << report.err;
  EXPECT_EQ(without_timings(ReadFile(tmp.path() / "out/index.html")), without_timings(first));
}

TEST(SweepSpecErrors, BadYamlIsOneClearErrorAndExitTwo) {
  TempDir tmp;
  auto run = [&](const std::string& yaml) {
    std::ofstream(tmp.path() / "s.yaml") << yaml;
    return RunJanus("sweep " + (tmp.path() / "s.yaml").string());
  };
  const std::string head = "name: x\ndataset: /nonexistent\nqueries: [{traverse: q, camera: front}]\n";
  auto typo = run(head + "depth_treshold_m: [5]\n");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_THAT(typo.err, ::testing::HasSubstr("s.yaml:4: key 'depth_treshold_m': unknown key (did you mean 'depth_threshold_m'?)"));
  auto type = run(head + "top_n: five\n");
  EXPECT_EQ(type.exit_code, 2);
  EXPECT_THAT(type.err, ::testing::HasSubstr("s.yaml:4: key 'top_n': expected an integer, got 'five'"));
  auto range = run(head + "top_n: 0\n");
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_THAT(range.err, ::testing::HasSubstr("s.yaml:4: key 'top_n': SweepSpec::top_n = 0. Violated constraint: top_n >= 1"));
  auto anchor = run(head + "sequence_anchor: ahead\n");
  EXPECT_EQ(anchor.exit_code, 2);
  EXPECT_THAT(anchor.err, ::testing::HasSubstr("s.yaml:4: key 'sequence_anchor': 'ahead' is not one of centre, start, end"));
  auto global = run(head + "global_weight: -1\n");
  EXPECT_EQ(global.exit_code, 2);
  EXPECT_THAT(global.err, ::testing::HasSubstr("s.yaml:4: key 'global_weight': SweepSpec::global_weight = -1"));
  auto malformed = run("name: [x\n");
  EXPECT_EQ(malformed.exit_code, 2);
  EXPECT_THAT(malformed.err, ::testing::HasSubstr("malformed YAML"));
  // One line each, nothing written.
  for (const auto* r : {&typo, &type, &range, &anchor, &global, &malformed})
    EXPECT_EQ(std::count(r->err.begin(), r->err.end(), '\n'), 1) << r->err;
  EXPECT_FALSE(fs::exists("out/sweeps/x"));
  auto missing = run(head);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, ::testing::HasSubstr("/nonexistent"));
}

// One rule for every relative path of a sweep YAML: the current directory, for the dnn
// model files as for dataset and output (a standalone --features-config file keeps
// resolving against its own folder: tests/matcher/features_test.cc).
TEST(SweepSpecPaths, RelativePathsResolveAgainstTheCurrentDirectory) {
  TempDir tmp;
  fs::create_directories(tmp.path() / "sweeps");
  const fs::path yaml = tmp.path() / "sweeps/s.yaml";
  std::ofstream(yaml) << "name: x\ndataset: out/paper/dataset\noutput: out/sweeps/x\n"
                      << "queries: [{traverse: q, camera: front}]\n"
                      << "features: {type: dnn, dnn: {model: ../shared/models/m.cfg, config: m2.cfg, input_width: 320, input_height: 320}}\n";
  const SweepSpec spec = LoadSweepSpec(yaml);
  EXPECT_EQ(spec.dataset, fs::path("out/paper/dataset"));
  EXPECT_EQ(spec.output, fs::path("out/sweeps/x"));
  EXPECT_EQ(spec.features.Backend<DnnFeatureOptions>().model, "../shared/models/m.cfg");
  EXPECT_EQ(spec.features.Backend<DnnFeatureOptions>().config, "m2.cfg");
}

// sweep.resolved.yaml reads back into the same sweep: the same description and the same
// work units (keys), for every paper preset with either feature type and for a sweep with
// every kind of depth source.
TEST(ResolvedSweepYaml, ReadsBackIntoTheSameUnits) {
  TempDir tmp;
  fs::create_directories(tmp.path() / "data");
  auto round_trip = [&](const SweepSpec& spec) {
    const fs::path yaml = tmp.path() / (spec.name + ".resolved.yaml");
    WriteFileAtomic(yaml, ResolvedSweepYaml(spec));
    const SweepSpec back = LoadSweepSpec(yaml);
    EXPECT_EQ(back.Describe(), spec.Describe()) << ReadFile(yaml);
    const auto a = PlanUnits(spec), b = PlanUnits(back);
    ASSERT_EQ(a.size(), b.size()) << spec.name;
    for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].key, b[i].key) << spec.name << " unit " << i;
    ASSERT_EQ(back.depth_sources.size(), spec.depth_sources.size());
    for (size_t i = 0; i < spec.depth_sources.size(); ++i) {
      EXPECT_EQ(back.depth_sources[i].name, spec.depth_sources[i].name);
      EXPECT_EQ(back.depth_sources[i].noise_model, spec.depth_sources[i].noise_model);
      EXPECT_EQ(back.depth_sources[i].noise_severity, spec.depth_sources[i].noise_severity);
    }
    EXPECT_EQ(ResolvedSweepYaml(back), ResolvedSweepYaml(spec));
  };
  FeatureExtractorOptions builtin;
  builtin.Backend<BuiltinFeatureOptions>().channels = 64;
  builtin.Backend<BuiltinFeatureOptions>().colour_weight = 0.3;
  FeatureExtractorOptions learned;
  learned.type = "learned";
  for (const std::string& preset : PaperPresetNames())
    for (const FeatureExtractorOptions* f : {&builtin, &learned})
      round_trip(PaperPreset(preset, tmp.path() / "data", tmp.path() / "out", 2, *f));
  SweepSpec spec = PaperPreset("depth-quality", tmp.path() / "data", tmp.path() / "out", 2, builtin);
  spec.name = "every-source";
  NamedDepthSource stereo{"stereo", 0, "", {}};
  stereo.options.type = "stereo";
  stereo.options.stereo.block_size = 7;
  NamedDepthSource external{"ext", 0, "", {}};
  external.options.type = "external";
  external.options.external.root = (tmp.path() / "depth").string();
  external.options.external.format = "png16";
  external.options.external.png_scale_m = 0.001;
  NamedDepthSource learned_depth{"mono", 0, "", {}};
  learned_depth.options.type = "learned";
  learned_depth.options.learned.align = "median";
  NamedDepthSource noisy{"noisy", 0, "", {}};
  noisy.options.type = "noisy";
  noisy.options.noisy.preset = "monocular-like";
  noisy.options.noisy.seed = 5;
  NamedDepthSource renamed{"my_noise", 0, "", {}};
  renamed.options.type = "noisy";
  renamed.options.noisy.models = {{"holes", 0.25}};
  spec.depth_sources = {stereo, external, learned_depth, noisy, renamed};
  spec.retrieval = "vlad";
  spec.qualitative = false;
  round_trip(spec);
  // Noise-sweep sources before a listed one: the order (the units') and their severity
  // columns stay.
  SweepSpec mixed = PaperPreset("depth-noise", tmp.path() / "data", tmp.path() / "out", 2, builtin);
  mixed.name = "mixed";
  mixed.depth_sources.push_back(stereo);
  const fs::path yaml = tmp.path() / "mixed.resolved.yaml";
  WriteFileAtomic(yaml, ResolvedSweepYaml(mixed));
  const SweepSpec back = LoadSweepSpec(yaml);
  const auto a = PlanUnits(mixed), b = PlanUnits(back);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].key, b[i].key) << "unit " << i;
  EXPECT_EQ(back.depth_sources.front().noise_model, "multiplicative_gaussian");
  EXPECT_EQ(back.depth_sources.back().name, "stereo");
}

// The runner and the Slurm planning step take the cache keys and unit files from these
// (experiments/stages.h):
// their text is what finds earlier runs' cache entries, so it stays as it was.
TEST(StageKeys, OneDefinitionOfTheSharedKeysAndUnitFiles) {
  VladOptions vlad;
  EXPECT_EQ(VladStageKey("/d/cache/features/f1", vlad),
            "vlad;store=/d/cache/features/f1;" + vlad.ConfigString());
  EXPECT_EQ(GlobalStageKey("/d/cache/features/f2", "K"), "global;store=/d/cache/features/f2;vlad=K");
  EXPECT_EQ(GlobalStageKey("/s", "K", /*halves_exchanged=*/true), "global;store=/s;vlad=K;halves_exchanged");
  NamedDepthSource gt;
  gt.name = "gt";
  EXPECT_EQ(KeypointDepthStageKey("/s", gt, false), "kpdepth;store=/s;source=" + gt.options.Describe() + ";cell_centre=0");
  EXPECT_EQ(KeypointDepthStageKey("/s", gt, true), "kpdepth;store=/s;source=" + gt.options.Describe() + ";cell_centre=1");
  WindowSpec windows;
  windows.max_seq_len = 12;
  windows.frame_skips = {1, 3};
  EXPECT_EQ(DistancesStageKey("/r", "/q", "K", 5, windows), "dist;ref=/r;query=/q;vlad=K;top_n=5;max_l=12;skips=1,3,");
  windows.anchor = SequenceAnchor::kStart;  // Other frames: another key.
  EXPECT_EQ(DistancesStageKey("/r", "/q", "K", 5, windows),
            "dist;ref=/r;query=/q;vlad=K;top_n=5;max_l=12;skips=1,3,;anchor=start");
  SweepSpec spec;
  spec.output = "/out/sweep";
  WorkUnit unit;
  unit.key = "some unit key";
  EXPECT_EQ(UnitPath(spec, unit), fs::path("/out/sweep/units") / (ContentHash("some unit key") + ".rows"));
}

}  // namespace
}  // namespace janus::experiments
