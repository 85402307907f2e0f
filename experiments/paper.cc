#include "experiments/paper.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <map>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "analysis/depth_quality/depth_quality.h"
#include "analysis/metrics.h"
#include "analysis/report/html_report.h"
#include "core/version.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/format.h"
#include "core/io.h"
#include "core/logging.h"
#include "core/progress.h"
#include "experiments/cache.h"
#include "experiments/runner.h"
#include "matcher/depth/depth_source.h"
#include "matcher/learned_features.h"
#include "matcher/parallel.h"
#include "matcher/seq2single.h"
#include "sim/render/backends.h"
#include "sim/render/dataset_render.h"
#include "sim/render/renderer.h"
#include "sim/scene.h"
#include "sim/traverse.h"
#include "sim/world.h"

namespace fs = std::filesystem;

namespace janus::experiments {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::vector<double> Range(double from, double to, double step) {
  std::vector<double> v;
  for (double x = from; x <= to + 1e-9; x += step) v.push_back(x);
  return v;
}

const std::vector<int> kPaperSeqLens = {1, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24};
// Candidates per query, chosen with the start anchor on the validation world (docs/experiments.md).
constexpr int kPaperTopN = 20;
// Every query drives the reference's way with its front camera, so it sees the places of the
// reference frames after its own (whose rear cameras look back at them): each candidate's
// sequence starts at it. Chosen on the validation world, docs/experiments.md.
constexpr SequenceAnchor kPaperAnchor = SequenceAnchor::kStart;
// seq2single's global term with the learned model's retrieval descriptor (SweepSpec::
// global_weight), chosen on the validation worlds (docs/learning.md "A global term in
// seq2single"). Builtin features keep the paper's score (0): their VLAD's distances have
// another scale and the weight was not chosen for them.
constexpr double kPaperGlobalWeight = 2;

double PaperGlobalWeight(const PaperOptions& options) {
  if (options.global_weight) return *options.global_weight;
  return options.features == "learned" ? kPaperGlobalWeight : 0;
}

// How the report says where the sequences lie.
std::string SequenceDescription(SequenceAnchor anchor) {
  switch (anchor) {
    case SequenceAnchor::kStart: return "starts at it (the frames after it look back at what the query sees)";
    case SequenceAnchor::kEnd: return "ends at it";
    case SequenceAnchor::kCentre: break;
  }
  return "is centred on it";
}

struct PresetInfo {
  const char* name;
  const char* figure;   // The paper figure it reproduces.
  const char* shows;    // One line: what it shows.
};

const std::vector<PresetInfo>& Presets() {
  static const std::vector<PresetInfo> presets = {
      {"compare", "Fig. 4",
       "Recall vs localisation radius (0-60 m) for NetVLAD (VLAD top-1), LoST-X, LoST-X without "
       "its layout check, and seq2single with l = 1 and 12 (d = 50 m is the paper's setting "
       "for similar conditions, 10 m for different ones), queries in overcast_autumn, "
       "overcast_summer, dawn_winter and night_autumn against the overcast_autumn rear "
       "reference."},
      {"grid-similar", "Fig. 6",
       "Recall at 30 m over depth threshold d (5-100 m) x sequence length l (1-24) for queries "
       "in similar conditions (overcast_autumn, overcast_summer)."},
      {"grid-different", "Fig. 7",
       "The same grid for queries in different conditions (dawn_winter, night_autumn)."},
      {"camera-speed", "Fig. 8",
       "The d x l grids at frame skip 1x, 2x and 4x (camera speed), for a similar "
       "(overcast_summer) and a different (night_autumn) query."},
      {"depth-quality", "Fig. 9",
       "The d x l grid with ground-truth depth vs estimated depth (the learned monocular "
       "network of models/janus-depth-v2, stereo SGBM on the rendered pair, the "
       "monocular-like noise preset), beside the depth-quality metrics of each source on the "
       "reference traverse."},
      {"depth-noise", "janus extension",
       "Recall over multiplicative depth noise severity (relative sigma 0-0.5) x d, l = 1 and 12."},
      {"appearance-change", "janus extension",
       "Recall over the appearance-change degree alpha (overcast_autumn toward night_autumn, "
       "and toward dawn_winter) x d, l = 1 and 12."},
  };
  return presets;
}

// A key that changes whenever the generated dataset would change.
std::string DatasetKey(const sim::Scene& scene, const std::vector<sim::TraversePlan>& plans,
                       const sim::RigOptions& rig) {
  std::ostringstream k;
  // layout=2: traverse.yaml names an interpolated condition's presets and alpha.
  k << "janus " << kVersion << ";layout=2;scene=" << ContentHash(sim::SceneToJson(scene))
    << ";rig=" << rig.width << "x" << rig.height << "," << rig.hfov_deg;
  for (const auto& p : plans) {
    k << ";" << p.info.name << ":" << p.info.condition << ":" << p.poses.size() << ":";
    for (const auto& c : p.cameras) k << c.name << ",";
    if (!p.poses.empty())
      k << p.poses.front().world_from_vehicle.translation.transpose() << "|"
        << p.poses.back().world_from_vehicle.translation.transpose();
  }
  return k.str();
}

}  // namespace

void PaperOptions::Check() const {
  JANUS_CHECK_OPTION(PaperOptions, scale, scale == "tiny" || scale == "default" || scale == "full" || scale == "heldout" ||
                                         scale == "heldout2" || scale == "heldout3");
  JANUS_CHECK_OPTION(PaperOptions, threads, threads >= 0);
  JANUS_CHECK_OPTION(PaperOptions, top_n, top_n >= 0 && top_n <= 10000);
  JANUS_CHECK_OPTION(PaperOptions, features, features == "learned" || features == "builtin");
  if (global_weight) CheckGlobalWeight("PaperOptions", *global_weight);
  for (const auto& p : presets) {
    const auto& names = PaperPresetNames();
    if (std::find(names.begin(), names.end(), p) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw OptionViolation("PaperOptions", "presets", p, "each preset one of " + list);
    }
  }
}

const std::vector<std::string>& PaperPresetNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& p : Presets()) n.push_back(p.name);
    return n;
  }();
  return names;
}

sim::WorldSpec PaperWorld(const PaperOptions& options) {
  const fs::path yaml = options.scenes_dir / (options.scale + ".yaml");
  sim::WorldSpec spec = sim::LoadWorldSpec(yaml);
  const double spacing = spec.traverses.empty() ? 4.0 : spec.traverses.front().frame_spacing_m;
  for (const char* cam : {"front", "rear", "rear_right"})
    if (std::find(spec.rig.cameras.begin(), spec.rig.cameras.end(), cam) == spec.rig.cameras.end())
      spec.rig.cameras.push_back(cam);
  spec.traverses.clear();
  auto add = [&](const std::string& name, const std::string& preset, const std::string& to,
                 double alpha, std::vector<std::string> cameras) {
    sim::TraverseOptions t;
    t.name = name;
    t.direction = "forward";
    if (to.empty()) {
      t.condition.preset = preset;
    } else {
      t.condition.from = preset;
      t.condition.to = to;
      t.condition.alpha = alpha;
    }
    t.frame_spacing_m = spacing;
    t.scene_change_fraction = name == "reference" ? 0.0 : 0.3;
    t.cameras = std::move(cameras);
    t.Check();
    spec.traverses.push_back(t);
  };
  add("reference", "overcast_autumn", "", 0, {"rear", "rear_right"});
  add("query_autumn", "overcast_autumn", "", 0, {"front"});
  add("query_summer", "overcast_summer", "", 0, {"front"});
  add("query_winter", "dawn_winter", "", 0, {"front"});
  add("query_night", "night_autumn", "", 0, {"front"});
  for (double a : {0.25, 0.5, 0.75}) {
    char n[64];
    std::snprintf(n, sizeof(n), "alpha_night_%03d", static_cast<int>(a * 100 + 0.5));
    add(n, "overcast_autumn", "night_autumn", a, {"front"});
    std::snprintf(n, sizeof(n), "alpha_winter_%03d", static_cast<int>(a * 100 + 0.5));
    add(n, "overcast_autumn", "dawn_winter", a, {"front"});
  }
  return spec;
}

FeatureExtractorOptions PaperFeatures(const PaperOptions& options) {
  FeatureExtractorOptions f;
  f.type = options.features;
  LearnedFeatureOptions& learned = f.Backend<LearnedFeatureOptions>();
  learned.model = options.model;
  if (f.type == "learned") learned.model = learned.ResolvedModel();
  return f;
}

SweepSpec PaperPreset(const std::string& name, const fs::path& dataset, const fs::path& output,
                      int threads, const FeatureExtractorOptions& features) {
  SweepSpec s;
  s.name = name;
  s.features = features;
  s.dataset = dataset;
  s.output = output / name;
  s.reference = {"reference", "rear"};
  s.top_n = kPaperTopN;
  s.threads = threads;
  s.radius_m = 30;
  s.radii_m = Range(0, 60, 5);
  s.methods = {"seq2single"};
  s.sequence_anchor = kPaperAnchor;
  s.global_weight = features.type == "learned" ? kPaperGlobalWeight : 0;
  DepthSourceOptions gt;
  gt.type = "gt";
  s.depth_sources = {{"gt", 0, "", gt}};
  const std::vector<double> d_grid = Range(5, 100, 5);
  auto q = [](const std::string& t) { return TraverseCamera{t, "front"}; };
  if (name == "compare") {
    s.queries = {q("query_autumn"), q("query_summer"), q("query_winter"), q("query_night")};
    s.methods = {"vlad_top1", "lostx", "lostx_no_layout", "seq2single"};
    s.depth_threshold_m = {10, 50};
    s.seq_len = {1, 12};
  } else if (name == "grid-similar" || name == "grid-different") {
    s.queries = name == "grid-similar"
                    ? std::vector<TraverseCamera>{q("query_autumn"), q("query_summer")}
                    : std::vector<TraverseCamera>{q("query_winter"), q("query_night")};
    s.depth_threshold_m = d_grid;
    s.seq_len = kPaperSeqLens;
  } else if (name == "camera-speed") {
    s.queries = {q("query_summer"), q("query_night")};
    s.depth_threshold_m = d_grid;
    s.seq_len = kPaperSeqLens;
    s.frame_skip = {1, 2, 4};
  } else if (name == "depth-quality") {
    s.queries = {q("query_summer"), q("query_night")};
    s.depth_threshold_m = d_grid;
    s.seq_len = kPaperSeqLens;
    DepthSourceOptions stereo;
    stereo.type = "stereo";
    DepthSourceOptions mono;
    mono.type = "noisy";
    mono.noisy.preset = "monocular-like";
    DepthSourceOptions learned;
    learned.type = "learned";  // The committed models/janus-depth-v2 (docs/depth_and_baselines.md).
    s.depth_sources.push_back({"learned-monocular", 0, "", learned});
    s.depth_sources.push_back({"stereo", 0, "", stereo});
    s.depth_sources.push_back({"monocular-like", 0, "", mono});
  } else if (name == "depth-noise") {
    s.queries = {q("query_summer"), q("query_night")};
    s.depth_threshold_m = d_grid;
    s.seq_len = {1, 12};
    s.depth_sources.clear();
    for (double sev : {0.0, 0.05, 0.1, 0.2, 0.3, 0.5}) {
      DepthSourceOptions o;
      o.type = "noisy";
      DepthNoiseModelOptions m;
      m.type = "multiplicative_gaussian";
      m.severity = sev;
      o.noisy.models = {m};
      char n[64];
      std::snprintf(n, sizeof(n), "multiplicative_gaussian_%g", sev);
      s.depth_sources.push_back({n, sev, "multiplicative_gaussian", o});
    }
  } else if (name == "appearance-change") {
    s.queries = {q("query_autumn"), q("alpha_night_025"), q("alpha_night_050"),
                 q("alpha_night_075"), q("query_night"), q("alpha_winter_025"),
                 q("alpha_winter_050"), q("alpha_winter_075"), q("query_winter")};
    s.depth_threshold_m = d_grid;
    s.seq_len = {1, 12};
  } else {
    JANUS_INPUT_ERROR("unknown paper preset '" << name << "'");
  }
  s.Check();
  return s;
}

bool GenerateDatasetIfNeeded(const sim::WorldSpec& spec, const fs::path& folder,
                             const std::string& name, const std::string& generator) {
  const sim::Scene scene = sim::GenerateWorld(spec.world);
  std::vector<sim::TraversePlan> plans;
  long total_frames = 0;
  for (const auto& t : spec.traverses) {
    plans.push_back(sim::PlanTraverse(scene, t, spec.rig));
    total_frames += static_cast<long>(plans.back().poses.size() * plans.back().cameras.size());
  }
  const std::string key = DatasetKey(scene, plans, spec.rig);
  const fs::path marker = folder / "generated.key";
  if (fs::exists(marker) && ReadFile(marker) == key) {
    JANUS_LOG_INFO("{}: reusing the dataset in {}", generator, folder.string());
    return false;
  }
  if (fs::exists(folder)) {
    if (!fs::exists(folder / "dataset.yaml") && !fs::is_empty(folder))
      JANUS_INPUT_ERROR(folder.string() << ": exists and is not a janus dataset; not overwriting");
    fs::remove_all(folder);  // A stale or partial dataset of ours: regenerate.
  }
  sim::RegisterBuiltinRenderers();
  auto renderer = sim::CreateRenderer("vtk");
  DatasetInfo info;
  info.name = name;
  info.generator = generator;
  info.generator_version = kVersion;
  info.seed = spec.world.seed;
  JANUS_LOG_INFO("{}: generating {} ({} frames to render)", generator, folder.string(), total_frames);
  sim::WriteGeneratedDataset(scene, plans, info, folder, renderer.get());
  WriteFileAtomic(marker, key);
  return true;
}

namespace {

constexpr int kPaperAlignmentPoints = 5000;

// Depth quality of the estimated sources against gt on the reference (rear) camera.
std::vector<std::vector<std::string>> DepthQualityTable(const SweepSpec& spec,
                                                        const fs::path& out_dir, int threads) {
  std::vector<std::vector<std::string>> table;
  const Dataset dataset = Dataset::Open(spec.dataset);
  const std::string& t = spec.reference.traverse;
  const std::string& c = spec.reference.camera;
  const int frames = dataset.ReadTraverse(t).num_frames;
  DepthQualityOptions qopt;
  // The per-frame scale-and-shift fit (two parameters) on at most this many pixels on a
  // regular stride: within 0.4 % in scale and 3 cm in shift of the fit on 20 000 (paper
  // world, monocular-like source, ten frames) at a quarter of the cost, which was the
  // largest share of the job after rendering (docs/performance.md).
  qopt.alignment.max_points = kPaperAlignmentPoints;
  for (const auto& src : spec.depth_sources) {
    if (src.options.type == "gt") continue;
    auto source = DepthSource::Create(src.options);
    source->Validate(dataset, t, c);
    std::vector<DepthFrameQuality> per(frames);
    Progress progress("depth quality " + src.name, frames);
    ParallelFor(frames, threads, [&](long f) {
      per[f] = EvaluateDepthFrame(qopt, static_cast<int>(f), source->Depth(dataset, t, c, f),
                                  dataset.ReadDepth(t, c, f));
      progress.Tick();
    });
    progress.Finish();
    DepthQuality q(qopt);
    for (const auto& p : per) q.Add(p);
    const std::string csv = q.SummaryCsv(t, c, src.name);
    WriteFileAtomic(out_dir / ("depth_quality_" + src.name + ".csv"), csv);
    CsvReader rows(csv);
    bool header = true;
    while (rows.Next()) {
      if (header) {
        if (table.empty()) table.push_back(rows.fields());
        header = false;
        continue;
      }
      table.push_back(rows.fields());
    }
  }
  return table;
}

}  // namespace

std::vector<std::vector<std::string>> PaperSummaryTable(const std::vector<ResultRow>& compare,
                                                        const std::vector<ResultRow>& grids) {
  auto get = [](const ResultRow& r, const std::string& k) {
    const auto it = r.params.find(k);
    return it == r.params.end() ? std::string() : it->second;
  };
  auto fixed = [](double v) {
    if (std::isnan(v)) return std::string("-");
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.3f", v);
    return std::string(buf);
  };
  const std::string at30 = RecallMetric(30), at60 = RecallMetric(60);
  std::vector<std::string> queries;  // In the order of the compare rows.
  for (const ResultRow& r : compare)
    if (get(r, "method") == "vlad_top1" && r.metric == at60 &&
        std::find(queries.begin(), queries.end(), get(r, "query_traverse")) == queries.end())
      queries.push_back(get(r, "query_traverse"));
  if (queries.empty()) return {};
  std::vector<std::vector<std::string>> table = {
      {"query", "chance @30 m / @60 m", "global top-1 within 60 m", "its 95 % interval (Wilson)",
       "global top-1 within 30 m", "seq2single best cell within 30 m (grid presets)", "at",
       "best cell - global top-1 @30 m", "l = 12 / l = 1 at the best cell's d"}};
  for (const std::string& q : queries) {
    const std::map<std::string, std::string> global = {{"method", "vlad_top1"}, {"query_traverse", q}};
    const std::map<std::string, std::string> chance = {{"method", "chance"}, {"query_traverse", q}};
    const double g60 = FindValue(compare, global, at60);
    const double g30 = FindValue(compare, global, at30);
    const double n = FindValue(compare, global, "queries");
    const ResultRow* best = nullptr;
    for (const ResultRow& r : grids)
      if (get(r, "method") == "seq2single" && get(r, "query_traverse") == q && r.metric == at30 &&
          !std::isnan(r.value) && (!best || r.value > best->value))
        best = &r;
    std::string at = "-", ls = "-", margin = "-";
    double best_value = std::nan("");
    if (best) {
      best_value = best->value;
      at = "d=" + get(*best, "d") + " l=" + get(*best, "l") + " (" + get(*best, "depth_source") + ", skip " +
           get(*best, "skip") + ")";
      std::map<std::string, std::string> cell = {{"method", "seq2single"}, {"query_traverse", q},
                                                 {"depth_source", get(*best, "depth_source")},
                                                 {"d", get(*best, "d")}, {"skip", get(*best, "skip")}};
      cell["l"] = "12";
      const double l12 = FindValue(grids, cell, at30);
      cell["l"] = "1";
      ls = fixed(l12) + " / " + fixed(FindValue(grids, cell, at30));
      if (!std::isnan(g30)) {
        char buf[32];
        std::snprintf(buf, sizeof(buf), "%+.3f", best_value - g30);
        margin = buf;
      }
    }
    table.push_back({q, fixed(FindValue(compare, chance, at30)) + " / " + fixed(FindValue(compare, chance, at60)),
                     fixed(g60), std::isnan(n) ? "-" : WilsonIntervalText(g60, static_cast<int>(n)), fixed(g30),
                     fixed(best_value), at, margin, ls});
  }
  return table;
}

PaperSummary RunPaper(const PaperOptions& options) {
  options.Check();
  PaperSummary summary;
  const auto t_all = Clock::now();
  const sim::WorldSpec world = PaperWorld(options);
  const fs::path dataset = options.output / "dataset";
  fs::create_directories(options.output);
  auto t0 = Clock::now();
  GenerateDatasetIfNeeded(world, dataset, "paper-" + options.scale);
  summary.seconds.push_back({"generate + render", Since(t0)});

  std::vector<std::string> presets = options.presets;
  if (presets.empty()) presets = PaperPresetNames();
  HtmlReport index("janus: Look No Deeper (Garg et al., ICRA 2019) reproduced on "
                             "rendered data, scale '" + options.scale + "'");
  const Dataset ds = Dataset::Open(dataset);
  index.Paragraph("World: " + world.source + " (seed " + std::to_string(world.world.seed) +
                  ", route " + std::to_string(static_cast<int>(world.world.route.length_m)) +
                  " m, " + std::to_string(world.rig.width) + "x" + std::to_string(world.rig.height) +
                  " cameras, " + std::to_string(ds.ReadTraverse("reference").num_frames) +
                  " frames per traverse). Dataset: dataset/. Reference: rear camera of "
                  "'reference' (overcast_autumn); queries: front cameras of other forward "
                  "traverses (opposing viewpoints). seq2single re-ranks the global top-" +
                  std::to_string(options.top_n > 0 ? options.top_n : kPaperTopN) + "; each candidate's reference sequence " +
                  SequenceDescription(options.sequence_anchor.value_or(kPaperAnchor)) +
                  (PaperGlobalWeight(options) > 0
                       ? "; every keypoint distance of a reference frame has g (1 - cos) of the two "
                         "images' global descriptors added, g = " +
                             ShortestDouble(PaperGlobalWeight(options)) + " (0 is the paper's score)"
                       : std::string()) +
                  ". janus " + std::string(kVersion) +
                  " (commit " + kGitCommit + ").");
  std::vector<std::vector<std::string>> timing_rows;
  std::vector<ResultRow> compare_rows, grid_rows;  // For the summary.
  for (const auto& name : presets) {
    const PresetInfo* info = nullptr;
    for (const auto& p : Presets())
      if (p.name == name) info = &p;
    SweepSpec spec = PaperPreset(name, dataset, options.output, options.threads, PaperFeatures(options));
    if (options.top_n > 0) spec.top_n = options.top_n;
    if (options.sequence_anchor) spec.sequence_anchor = *options.sequence_anchor;
    if (options.global_weight) spec.global_weight = *options.global_weight;
    t0 = Clock::now();
    RunOptions run;
    run.threads = options.threads;
    const SweepSummary s = RunSweep(spec, run);
    const double secs = Since(t0);
    summary.seconds.push_back({name, secs});
    JANUS_LOG_INFO("paper: {} done in {:.1f} s", name, secs);
    index.Section(std::string(name) + " (" + info->figure + ")");
    index.Paragraph(info->shows);
    // The preset's first figures, linked to its full report.
    const fs::path figs = spec.output / "figures";
    int shown = 0;
    std::vector<fs::path> pngs;
    if (fs::exists(figs))
      for (const auto& e : fs::directory_iterator(figs))
        if (e.path().extension() == ".png") pngs.push_back(e.path());
    std::sort(pngs.begin(), pngs.end());
    for (const auto& p : pngs) {
      const std::string stem = p.stem().string();
      if (stem.find("_surface") != std::string::npos && name != "grid-similar" &&
          name != "grid-different")
        continue;
      if (shown++ >= 6) break;
      index.Figure(options.output, name + "/figures/" + stem, stem);
    }
    index.Paragraph("Full report: " + name + "/index.html; results: " + name +
                    "/results.sqlite and " + name + "/results.csv.");
    if (name == "depth-quality") {
      t0 = Clock::now();
      const auto table = DepthQualityTable(spec, options.output / name, options.threads);
      summary.seconds.push_back({"depth-quality metrics", Since(t0)});
      if (!table.empty()) {
        index.Paragraph("Depth quality of each estimated source against ground truth on the "
                        "reference (rear) camera, raw and after a robust scale-and-shift "
                        "alignment (Ceres, Cauchy loss, fitted per frame on at most " +
                        std::to_string(kPaperAlignmentPoints) +
                        " pixels on a regular stride), per depth band:");
        index.Table(table.front(), {table.begin() + 1, table.end()});
      }
    }
    timing_rows.push_back({name, std::to_string(s.units_total), std::to_string(s.cells)});
    if (name == "compare" || name == "grid-similar" || name == "grid-different") {
      std::vector<ResultRow> rows = ReadResultsDb(spec.output / "results.sqlite");
      auto& into = name == "compare" ? compare_rows : grid_rows;
      into.insert(into.end(), std::make_move_iterator(rows.begin()), std::make_move_iterator(rows.end()));
    }
  }
  const auto at_a_glance = PaperSummaryTable(compare_rows, grid_rows);
  if (!at_a_glance.empty()) {
    index.Section("At a glance: opposing viewpoints per condition");
    index.Paragraph("From compare (the global top-1) and the grid presets (seq2single's best cell over d x l); "
                    "reference rear, queries front. Chance is a reference frame drawn at random. The "
                    "interval treats the queries as independent, and the best cell is the best of many, "
                    "so both read optimistic.");
    index.Table(at_a_glance.front(), {at_a_glance.begin() + 1, at_a_glance.end()});
  }
  summary.seconds.push_back({"total", Since(t_all)});
  index.Section("Timings (this run, wall seconds)");
  std::vector<std::vector<std::string>> rows;
  for (const auto& [stage, sec] : summary.seconds) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.1f", sec);
    rows.push_back({stage, buf});
  }
  index.Table({"stage", "seconds"}, rows);
  summary.index = options.output / "index.html";
  index.Write(summary.index);
  return summary;
}

}  // namespace janus::experiments
