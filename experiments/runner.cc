#include "experiments/runner.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <sstream>

#include "analysis/ground_truth.h"
#include "analysis/chance.h"
#include "analysis/metrics.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/format.h"
#include "core/io.h"
#include "core/logging.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/safe_path.h"
#include "experiments/cache.h"
#include "experiments/figures.h"
#include "experiments/qualitative.h"
#include "experiments/stages.h"
#include "matcher/baselines/baselines.h"
#include "matcher/depth/depth_source.h"
#include "matcher/feature_store.h"
#include "matcher/parallel.h"
#include "matcher/pipeline.h"
#include "matcher/place_matcher.h"
#include "matcher/learned_features.h"
#include "matcher/retrieval.h"
#include "matcher/seq2single.h"
#include "sim/render/backends.h"
#include "sim/render/renderer.h"

namespace fs = std::filesystem;

namespace janus::experiments {

void RunOptions::Check() const {
  JANUS_CHECK_OPTION(RunOptions, shard_count, shard_count >= 1);
  JANUS_CHECK_OPTION(RunOptions, shard_index, shard_index >= 0 && shard_index < shard_count);
  JANUS_CHECK_OPTION(RunOptions, threads, threads >= 0);
}

std::string SweepSummary::BriefReport() const {
  std::ostringstream s;
  s << "sweep " << output.string() << ": " << units_total << " units (" << units_run
    << " computed, " << units_reused << " reused), " << cells << " cells";
  for (const auto& t : timings) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "; %s %.2fs", t.stage.c_str(), t.seconds);
    s << buf;
  }
  if (!database.empty()) s << "; results " << database.string();
  if (!report.empty()) s << "; report " << report.string();
  return s.str();
}

namespace {

using Clock = std::chrono::steady_clock;


class Timer {
 public:
  explicit Timer(std::vector<StageTiming>* out) : out_(out) {}
  void Add(const std::string& stage, Clock::time_point since, long items) {
    const double s = std::chrono::duration<double>(Clock::now() - since).count();
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& t : *out_)
      if (t.stage == stage) {
        t.seconds += s;
        t.items += items;
        return;
      }
    out_->push_back({stage, s, items});
  }

 private:
  std::vector<StageTiming>* out_;
  std::mutex mutex_;
};


// Unit files: a key line, then one row per line: k=v|k=v|...\tmetric\tvalue.
std::string SerializeRows(const std::string& key, const std::vector<ResultRow>& rows) {
  std::ostringstream s;
  s << "janus-unit " << key << "\n";
  for (const auto& r : rows) {
    bool first = true;
    for (const auto& [k, v] : r.params) {
      s << (first ? "" : "|") << k << "=" << v;
      first = false;
    }
    char buf[40];
    std::snprintf(buf, sizeof(buf), "%.17g", r.value);
    s << "\t" << r.metric << "\t" << buf << "\n";
  }
  s << "end\n";
  return s.str();
}

std::vector<ResultRow> ParseRows(const fs::path& path, const std::string& key) {
  const std::string text = ReadFile(path);
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  if (line != "janus-unit " + key)
    JANUS_INPUT_ERROR(path.string() << ": unit file does not belong to this sweep unit");
  std::vector<ResultRow> rows;
  bool ended = false;
  while (std::getline(in, line)) {
    if (line == "end") {
      ended = true;
      break;
    }
    ResultRow r;
    const size_t t1 = line.find('\t'), t2 = line.rfind('\t');
    if (t1 == std::string::npos || t2 == t1) JANUS_INPUT_ERROR(path.string() << ": malformed row");
    for (const std::string& kv : t1 == 0 ? std::vector<std::string>{} : SplitFields(line.substr(0, t1), '|')) {
      const size_t eq = kv.find('=');
      if (eq == std::string::npos) JANUS_INPUT_ERROR(path.string() << ": malformed parameter");
      r.params[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    r.metric = line.substr(t1 + 1, t2 - t1 - 1);
    r.value = std::strtod(line.c_str() + t2 + 1, nullptr);
    rows.push_back(std::move(r));
  }
  if (!ended) JANUS_INPUT_ERROR(path.string() << ": truncated unit file");
  return rows;
}

void CheckTraverseCamera(const Dataset& d, const TraverseCamera& tc, const std::string& what) {
  if (!d.HasTraverse(tc.traverse))
    JANUS_INPUT_ERROR(what << ": dataset " << d.root().string() << " has no traverse '"
                           << tc.traverse << "'");
  const TraverseInfo t = d.ReadTraverse(tc.traverse);
  if (std::find(t.cameras.begin(), t.cameras.end(), tc.camera) == t.cameras.end())
    JANUS_INPUT_ERROR(what << ": traverse '" << tc.traverse << "' has no camera '" << tc.camera
                           << "'");
}

// Everything shared by all units of one sweep run.
struct Shared {
  const SweepSpec* spec = nullptr;
  std::unique_ptr<Dataset> dataset;
  std::unique_ptr<FeatureExtractor> extractor;
  StageCache cache{""};
  fs::path store_root;
  std::unique_ptr<FeatureStore> ref_store;
  MatchTraverse ref;
  GlobalDescriptors ref_global;
  std::string vlad_key;
  std::unique_ptr<Vlad> vlad;                // Retrieval vlad.
  const LearnedModel* learned = nullptr;     // Retrieval learned (owned by the extractor).
  MountedCamera ref_calib;
  int threads = 0;
};

// Global descriptors of tensors with the sweep's retrieval (VLAD or the learned head).
// `opposing`: the traverse's camera looks the other way than the reference's (the learned
// image_halves head then exchanges the query's halves).
GlobalDescriptors EncodeShared(const Shared& sh, const MatchTraverse& traverse, bool opposing = false) {
  if (sh.learned) return LearnedGlobalDescriptors(*sh.learned, traverse, sh.threads, opposing);
  return EncodeAll(*sh.vlad, traverse.tensors);
}

MatchTraverse TraverseFromStore(const FeatureStore& store, const Dataset& dataset,
                                const TraverseCamera& tc, int threads) {
  return MatchTraverseFromStore(store, dataset, tc.traverse, tc.camera,
                                dataset.root().string() + ":" + tc.traverse + "/" + tc.camera,
                                threads);
}

std::vector<std::vector<float>> KeypointDepthsFor(Shared& sh, const NamedDepthSource& src,
                                                  Timer& timer) {
  const auto t0 = Clock::now();
  auto out = KeypointDepthStage(sh.cache, sh.ref_store->folder(), src, sh.spec->sample_cell_centre, *sh.dataset,
                                sh.spec->reference, sh.ref, sh.ref_calib, sh.threads);
  timer.Add("depth", t0, sh.ref.num_frames());
  return out;
}

// Per-query distances over the widest window, cached.
std::vector<QueryDistances> DistancesFor(Shared& sh, const MatchTraverse& query,
                                         const fs::path& query_store, const Retrieval& retrieval,
                                         Timer& timer) {
  const SweepSpec& spec = *sh.spec;
  WindowSpec windows;
  windows.max_seq_len = *std::max_element(spec.seq_len.begin(), spec.seq_len.end());
  windows.frame_skips = spec.frame_skip;
  windows.anchor = spec.sequence_anchor;
  const auto t0 = Clock::now();
  auto all = DistancesStage(sh.cache, sh.ref_store->folder(), query_store, sh.vlad_key, spec.top_n, windows, sh.ref,
                            query, retrieval, sh.threads);
  timer.Add("distances", t0, query.num_frames());
  return all;
}

std::vector<QueryMatch> ToQueryMatches(const std::vector<MatchResult>& results,
                                       const Retrieval& wide) {
  std::vector<QueryMatch> out;
  out.reserve(results.size());
  for (const auto& r : results) {
    QueryMatch m;
    m.query = r.query;
    m.match = r.match;
    m.score = r.score;
    m.candidates = r.candidates;
    m.retrieved = wide.candidates[r.query];
    out.push_back(std::move(m));
  }
  return out;
}

// Where the matches land relative to the query (analysis/chance.h), when there are positions.
void AddOffsetRows(const std::map<std::string, std::string>& params,
                   const std::vector<QueryMatch>& matches, const GroundTruth& gt,
                   std::vector<ResultRow>* rows) {
  if (!gt.has_positions()) return;
  const MatchOffsetSummary o = MatchOffsets(matches, gt);
  rows->push_back({params, "match_offset_median_m", o.median_m});
  rows->push_back({params, "match_offset_mean_abs_m", o.mean_abs_m});
  rows->push_back({params, "match_ahead_0_56m", o.within_ahead_0_56m});
}

void AddMetricRows(const std::map<std::string, std::string>& params, const Metrics& m,
                   const SweepSpec& spec, bool with_recall_at_n, std::vector<ResultRow>* rows) {
  for (double r : spec.radii_m) rows->push_back({params, RecallMetric(r), m.recall_at(r)});
  if (std::find(spec.radii_m.begin(), spec.radii_m.end(), spec.radius_m) == spec.radii_m.end())
    rows->push_back({params, RecallMetric(spec.radius_m), m.recall_at(spec.radius_m)});
  rows->push_back({params, "pr_auc", m.pr_auc});
  rows->push_back({params, "misses", static_cast<double>(m.num_misses)});
  rows->push_back({params, "queries", static_cast<double>(m.num_queries)});
  if (with_recall_at_n)
    for (const auto& [n, v] : m.retrieval_recall_at_n)
      rows->push_back({params, "recall@" + std::to_string(n), v});
}

std::vector<ResultRow> RunUnit(Shared& sh, const WorkUnit& unit, Timer& timer, long* cells) {
  const SweepSpec& spec = *sh.spec;
  const TraverseCamera& qtc = spec.queries[unit.query_index];
  const NamedDepthSource& src = spec.depth_sources[unit.source_index];
  const Dataset& dataset = *sh.dataset;

  // Query features (cached in the store) and retrieval.
  auto t0 = Clock::now();
  const StoredFeatures qfeatures = FeaturesStage(dataset, qtc, *sh.extractor, sh.store_root);
  const fs::path& qfolder = qfeatures.folder;
  MatchTraverse query = TraverseFromStore(*qfeatures.store, dataset, qtc, sh.threads);
  CheckCompatible(sh.ref, query);
  timer.Add("features", t0, query.num_frames());

  t0 = Clock::now();
  const bool exchange = sh.learned != nullptr && sh.learned->GlobalFromImage() &&
                        CamerasLookOpposite(dataset, spec.reference.traverse, spec.reference.camera, dataset,
                                            qtc.traverse, qtc.camera);
  const GlobalDescriptors qglobal =
      GlobalStage(sh.cache, qfolder, sh.vlad_key, exchange, [&] { return EncodeShared(sh, query, exchange); });
  RetrievalOptions ropt;
  ropt.top_n = spec.top_n;
  const Retrieval retrieval = RetrieveTopN(sh.ref_global, qglobal, ropt);
  RetrievalOptions wide_opt;
  wide_opt.top_n = std::max(20, spec.top_n);
  const Retrieval wide = RetrieveTopN(sh.ref_global, qglobal, wide_opt);
  timer.Add("retrieval", t0, query.num_frames());

  // Ground truth and the unit's fixed parameters.
  const GroundTruth gt = GroundTruthFromDataset(dataset, spec.reference.traverse, qtc.traverse);
  const TraverseInfo qinfo = dataset.ReadTraverse(qtc.traverse);
  std::map<std::string, std::string> base = {
      {"sweep", spec.name},          {"ref_traverse", spec.reference.traverse},
      {"ref_camera", spec.reference.camera}, {"query_traverse", qtc.traverse},
      {"query_camera", qtc.camera},  {"condition", qinfo.condition}};
  if (!qinfo.condition_from.empty()) {  // An interpolated condition (sim/condition.h).
    base["condition_from"] = qinfo.condition_from;
    base["condition_to"] = qinfo.condition_to;
    base["alpha"] = ShortestDouble(qinfo.condition_alpha);
  }
  EvaluationOptions eopt;
  eopt.radius_m = spec.radius_m;
  eopt.max_radius_m = std::max(spec.radius_m,
                               *std::max_element(spec.radii_m.begin(), spec.radii_m.end()));
  eopt.radius_step_m = 1;

  std::vector<ResultRow> rows;
  MatchContext context{&sh.ref, &query, &retrieval, &sh.ref_global, &qglobal};

  // Depth-independent methods once per query traverse (in the first depth source's unit).
  if (unit.source_index == 0) {
    sh.ref.keypoint_depth_m.clear();  // These methods never see a depth source.
    t0 = Clock::now();
    for (const auto& method : spec.methods) {
      if (IsSequenceMatcher(method)) continue;  // Evaluated per grid cell below.
      auto matcher = CreatePlaceMatcher(method);
      matcher->Prepare(context);
      const auto results = MatchAll(*matcher, context, sh.threads);
      const auto matches = ToQueryMatches(results, wide);
      const Metrics m = Evaluate(matches, gt, eopt);
      auto params = base;
      params["method"] = matcher->Name();  // The canonical name (netvlad_top1 -> vlad_top1).
      AddMetricRows(params, m, spec, matcher->Capabilities().is_retrieval, &rows);
      AddOffsetRows(params, matches, gt, &rows);
    }
    // The chance level of every recall: a reference frame drawn at random.
    auto params = base;
    params["method"] = "chance";
    std::vector<double> radii = spec.radii_m;
    if (std::find(radii.begin(), radii.end(), spec.radius_m) == radii.end()) radii.push_back(spec.radius_m);
    for (double r : radii)
      rows.push_back({params, RecallMetric(r),
                      ChanceRecallAtRadius(gt, sh.ref.num_frames(), r)});
    timer.Add("baselines", t0, query.num_frames());
  }

  // seq2single itself is evaluated from the distances computed once per unit (EvaluateGrid);
  // any other sequence matcher is built per cell through the registry.
  bool want_s2s = false;
  std::vector<std::string> per_cell;
  for (const auto& method : spec.methods) {
    if (!IsSequenceMatcher(method)) continue;
    if (CanonicalPlaceMatcherName(method) == "seq2single") want_s2s = true;
    else per_cell.push_back(method);
  }
  if (!want_s2s && per_cell.empty()) return rows;

  // Depth of the reference keypoints for this source, then the whole grid.
  sh.ref.keypoint_depth_m = KeypointDepthsFor(sh, src, timer);
  auto src_params = base;
  src_params["depth_source"] = src.name;
  if (!src.noise_model.empty()) {
    src_params["noise_model"] = src.noise_model;
    src_params["noise_severity"] = ShortestDouble(src.noise_severity);
  }
  // Every sequence matcher's rows; the default adds no column, so earlier results read alike.
  if (spec.sequence_anchor != SequenceAnchor::kCentre) src_params["anchor"] = SequenceAnchorName(spec.sequence_anchor);

  if (want_s2s) {
    auto distances = DistancesFor(sh, query, qfolder, retrieval, timer);
    // The global term is added here, after the cache: the cached keypoint distances serve
    // every g. One query per task: the same values for any thread count.
    ParallelFor(static_cast<long>(distances.size()), sh.threads,
                [&](long q) { SetGlobalTerm(sh.ref_global, qglobal, spec.global_weight, &distances[q]); });
    t0 = Clock::now();
    GridSpec grid;
    grid.depth_thresholds_m = spec.depth_threshold_m;
    grid.seq_lens = spec.seq_len;
    grid.frame_skips = spec.frame_skip;
    grid.anchor = spec.sequence_anchor;
    const GridResult result = EvaluateGrid(distances, FlattenDepths(sh.ref), sh.ref.num_frames(),
                                           grid, sh.threads);
    for (size_t i_d = 0; i_d < grid.depth_thresholds_m.size(); ++i_d)
      for (size_t i_l = 0; i_l < grid.seq_lens.size(); ++i_l)
        for (size_t i_s = 0; i_s < grid.frame_skips.size(); ++i_s) {
          const auto matches = ToQueryMatches(result.At(i_d, i_l, i_s), wide);
          const Metrics m = Evaluate(matches, gt, eopt);
          auto params = src_params;
          params["method"] = "seq2single";
          if (spec.global_weight != 0) params["g"] = ShortestDouble(spec.global_weight);
          params["d"] = ShortestDouble(grid.depth_thresholds_m[i_d]);
          params["l"] = ShortestDouble(grid.seq_lens[i_l]);
          params["skip"] = ShortestDouble(grid.frame_skips[i_s]);
          AddMetricRows(params, m, spec, false, &rows);
          AddOffsetRows(params, matches, gt, &rows);
          ++*cells;
        }
    timer.Add("grid", t0, static_cast<long>(result.cells.size()));
    if (unit.source_index == 0 && spec.qualitative && query.num_frames() > 0) {
      // The paper's qualitative figures for the middle query at the cell with the longest
      // sequence and the depth threshold nearest 50 m.
      t0 = Clock::now();
      size_t i_d = 0, i_l = 0;
      for (size_t i = 0; i < grid.depth_thresholds_m.size(); ++i)
        if (std::abs(grid.depth_thresholds_m[i] - 50) < std::abs(grid.depth_thresholds_m[i_d] - 50))
          i_d = i;
      for (size_t i = 0; i < grid.seq_lens.size(); ++i)
        if (grid.seq_lens[i] > grid.seq_lens[i_l]) i_l = i;
      const int q = query.num_frames() / 2;
      const MatchResult& r = result.At(static_cast<int>(i_d), static_cast<int>(i_l), 0)[q];
      // The figures are drawn with VTK (qualitative.cc): they need what the vtk backend needs.
      sim::RegisterBuiltinRenderers();
      const std::string no_vtk = sim::RendererUnavailableReason("vtk");
      if (r.match >= 0 && no_vtk.empty()) {
        QualitativeOptions qo;
        qo.depth_threshold_m = grid.depth_thresholds_m[i_d];
        qo.seq_len = grid.seq_lens[i_l];
        qo.frame_skip = grid.frame_skips[0];
        qo.anchor = grid.anchor;
        fs::create_directories(spec.output / "qualitative");
        WriteQualitativeFigures(sh.ref, query, q, r.match, qo,
                                spec.output / "qualitative" / (qtc.traverse + "_" + qtc.camera));
      } else if (r.match >= 0) {
        JANUS_LOG_WARN("qualitative figures skipped: {}", no_vtk);
      }
      timer.Add("qualitative", t0, 1);
    }
  }

  for (const auto& method : per_cell) {
    t0 = Clock::now();
    std::string name;
    for (double d : spec.depth_threshold_m)
      for (int l : spec.seq_len)
        for (int s : spec.frame_skip) {
          auto matcher = CreateSequenceMatcher(
              method, {.depth_threshold_m = d, .seq_len = l, .frame_skip = s, .anchor = spec.sequence_anchor,
                       .threads = sh.threads});
          name = matcher->Name();
          matcher->Prepare(context);
          const auto results = MatchAll(*matcher, context, sh.threads);
          const Metrics m = Evaluate(ToQueryMatches(results, wide), gt, eopt);
          auto params = src_params;
          params["method"] = name;
          params["d"] = ShortestDouble(d);
          params["l"] = ShortestDouble(l);
          params["skip"] = ShortestDouble(s);
          AddMetricRows(params, m, spec, false, &rows);
          ++*cells;
        }
    timer.Add(name, t0, 0);
  }
  return rows;
}

}  // namespace

fs::path UnitPath(const SweepSpec& spec, const WorkUnit& unit) {
  return spec.output / "units" / (ContentHash(unit.key) + ".rows");
}

std::vector<WorkUnit> PlanUnits(const SweepSpec& spec) {
  std::vector<WorkUnit> units;
  for (size_t q = 0; q < spec.queries.size(); ++q)
    for (size_t s = 0; s < spec.depth_sources.size(); ++s) {
      WorkUnit u;
      u.query_index = static_cast<int>(q);
      u.source_index = static_cast<int>(s);
      std::ostringstream key;
      key << spec.Describe() << ";methods=";
      for (const auto& m : spec.methods) key << m << ",";
      key << ";query=" << spec.queries[q].traverse << "/" << spec.queries[q].camera
          << ";source=" << spec.depth_sources[s].name << ":"
          << spec.depth_sources[s].options.Describe() << ";d=";
      for (double d : spec.depth_threshold_m) key << ShortestDouble(d) << ",";
      key << ";l=";
      for (int l : spec.seq_len) key << l << ",";
      key << ";skip=";
      for (int x : spec.frame_skip) key << x << ",";
      key << ";radius=" << ShortestDouble(spec.radius_m) << ";radii=";
      for (double r : spec.radii_m) key << ShortestDouble(r) << ",";
      key << ";sweep=" << spec.name << ";dataset=" << fs::absolute(spec.dataset).string();
      u.key = key.str();
      units.push_back(std::move(u));
    }
  return units;
}

std::vector<ResultRow> CollectUnitRows(const SweepSpec& spec, bool require_all) {
  std::vector<ResultRow> rows;
  std::vector<std::string> missing;
  for (const auto& u : PlanUnits(spec)) {
    const fs::path p = UnitPath(spec, u);
    if (!fs::exists(p)) {
      missing.push_back(spec.queries[u.query_index].traverse + "/" +
                        spec.depth_sources[u.source_index].name);
      continue;
    }
    auto r = ParseRows(p, u.key);
    rows.insert(rows.end(), r.begin(), r.end());
  }
  if (require_all && !missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    JANUS_FAILURE("sweep '" << spec.name << "' is incomplete: " << missing.size()
                            << " unit(s) not finished (" << list
                            << "); run the missing shards, then merge again");
  }
  return rows;
}

SweepSummary RunSweep(const SweepSpec& spec, const RunOptions& options) {
  (void)SweepMethods();  // Registers the baseline place matchers.
  spec.Check();
  options.Check();
  CheckSweepOutput(spec);
  SweepSummary summary;
  summary.output = spec.output;
  Timer timer(&summary.timings);
  const std::vector<WorkUnit> units = PlanUnits(spec);
  summary.units_total = static_cast<int>(units.size());

  if (!options.merge_only) {
    Shared sh;
    sh.spec = &spec;
    sh.threads = ResolveThreads(options.threads ? options.threads : spec.threads);
    sh.dataset = std::make_unique<Dataset>(Dataset::Open(spec.dataset));
    CheckTraverseCamera(*sh.dataset, spec.reference, "reference");
    for (const auto& q : spec.queries) CheckTraverseCamera(*sh.dataset, q, "query");
    for (const auto& s : spec.depth_sources) {
      auto source = DepthSource::Create(s.options);
      source->Validate(*sh.dataset, spec.reference.traverse, spec.reference.camera);
    }
    RegisterBaselinePlaceMatchers();
    for (const auto& m : spec.methods) (void)CreatePlaceMatcher(m);

    // This shard's units that are not finished yet.
    std::vector<const WorkUnit*> todo;
    for (size_t i = 0; i < units.size(); ++i) {
      if (static_cast<int>(i % options.shard_count) != options.shard_index) continue;
      if (fs::exists(UnitPath(spec, units[i]))) {
        ++summary.units_reused;
        continue;
      }
      todo.push_back(&units[i]);
    }
    fs::create_directories(spec.output);
    if (!todo.empty()) {
      // What each method needs of the data (label maps), before any feature is extracted.
      for (const auto& method : spec.methods)
        for (const auto& q : spec.queries)
          CheckCapabilities(*CreatePlaceMatcher(method), sh.dataset.get(), spec.reference.traverse,
                            spec.reference.camera, q.traverse, q.camera);
      sh.extractor = FeatureExtractor::Create(spec.features);
      sh.store_root = DefaultFeatureStoreRoot(*sh.dataset);
      sh.cache = DatasetStageCache(*sh.dataset);
      auto t0 = Clock::now();
      StoredFeatures ref_features = FeaturesStage(*sh.dataset, spec.reference, *sh.extractor, sh.store_root);
      const fs::path ref_folder = ref_features.folder;
      sh.ref_store = std::move(ref_features.store);
      sh.ref = TraverseFromStore(*sh.ref_store, *sh.dataset, spec.reference, sh.threads);
      sh.ref_calib = sh.dataset->ReadCalib(spec.reference.traverse, spec.reference.camera);
      timer.Add("features", t0, sh.ref.num_frames());

      t0 = Clock::now();
      if (spec.ResolvedRetrieval() == "learned") {
        // The model's own global head: nothing to fit on the reference.
        const FeatureExtractorCapabilities caps = sh.extractor->Capabilities();
        JANUS_CHECK(caps.global_head != nullptr);  // SweepSpec::Check: learned retrieval needs learned features.
        sh.learned = caps.global_head;
        sh.vlad_key = caps.global_head_key;
      } else {
        sh.vlad = std::make_unique<Vlad>(VladStage(sh.cache, ref_folder, sh.ref.tensors, spec.vlad, &sh.vlad_key));
      }
      sh.ref_global = GlobalStage(sh.cache, ref_folder, sh.vlad_key, false, [&] { return EncodeShared(sh, sh.ref); });
      timer.Add("vlad", t0, sh.ref.num_frames());

      Progress progress("sweep " + spec.name + " units", static_cast<long>(todo.size()));
      for (const WorkUnit* u : todo) {
        auto rows = RunUnit(sh, *u, timer, &summary.cells);
        SortRows(&rows);
        WriteFileAtomic(UnitPath(spec, *u), SerializeRows(u->key, rows));
        ++summary.units_run;
        progress.Tick();
      }
    }
  }

  if (options.no_merge) return summary;
  const bool whole = options.merge_only || options.shard_count == 1;
  if (!whole) return summary;
  const auto t0 = Clock::now();
  const std::vector<ResultRow> rows = CollectUnitRows(spec, /*require_all=*/true);
  summary.database = spec.output / "results.sqlite";
  summary.csv = spec.output / "results.csv";
  // Provenance that does not depend on where the dataset or the output lives, so the same
  // sweep of the same data gives the same bytes anywhere.
  const Dataset dataset = Dataset::Open(spec.dataset);
  WriteResultsDb(summary.database, rows,
                 {{"sweep", spec.name},
                  {"dataset_name", dataset.info().name},
                  {"dataset_generator", dataset.info().generator + " " + dataset.info().generator_version},
                  {"dataset_seed", std::to_string(dataset.info().seed)},
                  {"describe", spec.Describe()}});
  WriteResultsCsv(summary.csv, rows);
  timer.Add("merge", t0, static_cast<long>(rows.size()));
  if (options.report) {
    const auto t1 = Clock::now();
    summary.report = WriteSweepReport(spec, rows, summary.timings);
    timer.Add("report", t1, 1);
  }
  return summary;
}

}  // namespace janus::experiments
