// janus match: Retrieve top-N candidates and match queries against references.
#include <algorithm>
#include <iostream>
#include <limits>
#include <optional>

#include <yaml-cpp/yaml.h>

#include "analysis/metrics.h"
#include "apps/commands.h"
#include "apps/matcher_flags.h"
#include "core/io.h"
#include "core/logging.h"
#include "core/safe_path.h"
#include "experiments/cache.h"
#include "experiments/stages.h"
#include "matcher/seq2single.h"

namespace janus::apps {

namespace {

// The matcher named `name`; a sequence matcher (seq2single, seq2single+layout: its
// Capabilities().uses_sequence) takes --seq-len, --frame-skip, --sequence-anchor and
// --depth-threshold.
std::unique_ptr<PlaceMatcher> MakeMatcher(const std::string& name, const Seq2SingleOptions& s2s) {
  if (IsSequenceMatcher(name))
    return CreateSequenceMatcher(name, {.depth_threshold_m = s2s.depth_threshold_m, .seq_len = s2s.seq_len,
                                        .frame_skip = s2s.frame_skip, .anchor = s2s.sequence_anchor,
                                        .threads = s2s.threads, .global_weight = s2s.global_weight});
  return CreatePlaceMatcher(name);
}

struct CachedCodebook {
  Vlad vlad;
  std::filesystem::path entry;  // The stage-cache folder holding vlad.npz.
  bool hit = false;             // Loaded from the cache (false: learnt now and cached).
};

// The VLAD codebook of a dataset reference traverse from the stage cache
// (<dataset>/cache/stages/vlad/<hash>/, experiments/cache.h), learnt and cached on a miss. The
// key is the feature-store entry (its folder and the write time of its tensors, so
// `janus extract --overwrite` invalidates it) and the VLAD options.
CachedCodebook CodebookFromCache(const LoadedTraverse& ref, const VladOptions& options) {
  namespace fs = std::filesystem;
  const fs::path tensors = ref.store->folder() / "tensors.f32";
  const long long mtime = static_cast<long long>(fs::last_write_time(tensors).time_since_epoch().count());
  const std::string key = "vlad;store=" + fs::weakly_canonical(ref.store->folder()).string() +
                          ";tensors_mtime=" + std::to_string(mtime) + ";" + options.ConfigString();
  experiments::StageCache cache = experiments::DatasetStageCache(*ref.dataset);
  CachedCodebook out;
  out.hit = cache.Has("vlad", key);
  out.entry = cache.GetOrBuild("vlad", key, [&](const fs::path& tmp) {
    Vlad::Train(ref.match.tensors, options).Save(tmp / "vlad.npz");
  });
  out.vlad = Vlad::Load(out.entry / "vlad.npz", options);
  JANUS_LOG_INFO("VLAD codebook {} {}", out.hit ? "from the cache:" : "learnt and cached:", out.entry.string());
  return out;
}

}  // namespace

void RegisterMatch(CLI::App* app) {
  CLI::App* cmd = app->add_subcommand("match", "Retrieve top-N candidates and match queries against references");
  struct Args {
    std::string dataset;
    TraversePairFlags traverses;
    std::string ref, query, ref_name, query_name;
    std::string matcher = "seq2single", out = "matches.csv", retrieval = "auto";
    int top_n = 5, threads = 0;
    Seq2SingleOptions s2s;
    bool centre = false, no_depth = false;
    FeatureFlags features;
    VladOptions vlad;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("dataset", a->dataset, "Dataset folder (dataset mode)");
  a->traverses.Add(cmd, "dataset mode", "default front");
  cmd->add_option("--ref", a->ref, "Reference seq2single folder (imgGlobalDesc/, kpDesc_C5Tensor/, depthData/)");
  cmd->add_option("--ref-name", a->ref_name, "<name> inside --ref (default: the only one)");
  cmd->add_option("--query", a->query, "Query seq2single folder");
  cmd->add_option("--query-name", a->query_name, "<name> inside --query");
  cmd->add_option("--matcher", a->matcher, "Place matcher (default seq2single), one of:\n" + PlaceMatcherHelp());
  cmd->add_option("--top-n", a->top_n, "Candidates per query (default 5)");
  cmd->add_option("--retrieval", a->retrieval,
                  "Global descriptor for top-N: vlad, learned (the learned model's head; needs "
                  "--features learned) or auto (learned with learned features, else vlad)")
      ->check(CLI::IsMember({"auto", "vlad", "learned"}));
  cmd->add_option("--seq-len", a->s2s.seq_len, "Sequence length l (default 12; 1 = single image)");
  cmd->add_option("--frame-skip", a->s2s.frame_skip, "Frame skip s (default 1)");
  cmd->add_option("--depth-threshold", a->s2s.depth_threshold_m, "Depth threshold d, metres (default 20)");
  AddSequenceAnchorOption(cmd, &a->s2s.sequence_anchor);
  cmd->add_option("--global-weight", a->s2s.global_weight,
                  "seq2single's global term g: g (1 - cos) of the query's and each reference frame's "
                  "retrieval descriptors added to every keypoint distance (default 0, the paper's score; "
                  "`janus paper` uses 2 with learned features)");
  cmd->add_flag("--cell-centre-depth", a->centre, "Sample keypoint depth at the cell centre");
  cmd->add_flag("--no-depth", a->no_depth, "Ignore depth (no depth filter: d is recorded as inf)");
  cmd->add_option("--vlad-clusters", a->vlad.num_clusters, "VLAD codebook size K (default 64)");
  cmd->add_option("--vlad-pca", a->vlad.pca_dims, "PCA-whitening dims (default 0 = off)");
  cmd->add_option("--threads", a->threads, "Threads (default all)");
  cmd->add_option("-o,--output", a->out, "matches.csv to write (default ./matches.csv)");
  a->features.Add(cmd);
  cmd->callback([a] {
    CheckOutputFile(a->out, "janus match --output", "matches CSV");
    TraverseSource ref, query;
    if (!a->ref.empty() || !a->query.empty()) {
      if (a->ref.empty() || a->query.empty()) JANUS_INPUT_ERROR("--ref and --query go together");
      ref.seq2single_root = a->ref;
      ref.name = a->ref_name;
      query.seq2single_root = a->query;
      query.name = a->query_name;
    } else {
      if (a->dataset.empty() || a->traverses.ref_traverse.empty() || a->traverses.query_traverse.empty())
        JANUS_INPUT_ERROR("janus match needs DATASET --ref-traverse T --query-traverse T, or --ref DIR --query DIR");
      ref.dataset = query.dataset = a->dataset;
      ref.traverse = a->traverses.ref_traverse;
      ref.camera = a->traverses.ref_camera;
      query.traverse = a->traverses.query_traverse;
      query.camera = a->traverses.query_camera;
    }
    a->s2s.threads = a->threads;
    if (a->no_depth) a->s2s.depth_threshold_m = std::numeric_limits<double>::infinity();
    a->s2s.Check();
    // What the matcher needs, checked before any feature is extracted.
    {
      const auto probe = MakeMatcher(a->matcher, a->s2s);
      std::unique_ptr<Dataset> ds;
      if (!ref.is_seq2single()) {
        ds = std::make_unique<Dataset>(Dataset::Open(a->dataset));
        for (const auto& [t, c] : {std::pair(ref.traverse, ref.camera), std::pair(query.traverse, query.camera)}) {
          const TraverseInfo info = ds->ReadTraverse(t);
          if (std::find(info.cameras.begin(), info.cameras.end(), c) == info.cameras.end())
            JANUS_INPUT_ERROR((ds->root() / t / "traverse.yaml").string()
                              << ": traverse '" << t << "' has no camera '" << c << "'");
        }
      }
      CheckCapabilities(*probe, ds.get(), ref.traverse, ref.camera, query.traverse, query.camera);
    }
    LoadOptions lo;
    lo.features = a->features.Resolve();
    lo.store_root = a->features.store;
    lo.depth.sample_cell_centre = a->centre;
    lo.load_depth = !a->no_depth;
    lo.threads = a->threads;
    const auto r = LoadTraverse(ref, lo);
    LoadOptions qlo = lo;
    qlo.load_depth = false;  // seq2single filters reference keypoints only
    const auto q = LoadTraverse(query, qlo);
    // Without reference depth there is no depth filter: record d as what it is (inf).
    if (!r->match.has_depth()) a->s2s.depth_threshold_m = std::numeric_limits<double>::infinity();
    std::unique_ptr<PlaceMatcher> matcher = MakeMatcher(a->matcher, a->s2s);
    PipelineOptions po;
    po.retrieval.top_n = a->top_n;
    po.vlad = a->vlad;
    po.threads = a->threads;
    std::unique_ptr<LearnedModel> learned;
    if (a->retrieval == "learned" && lo.features.type != "learned")
      JANUS_INPUT_ERROR("--retrieval learned needs --features learned (got --features " << lo.features.type << ")");
    if (lo.features.type == "learned" && a->retrieval != "vlad") {
      learned = LearnedModel::Load(lo.features.Backend<LearnedFeatureOptions>().ResolvedModel());
      po.learned = learned.get();
    }
    std::optional<CachedCodebook> codebook;
    if (!po.learned && !(r->global && q->global) && r->dataset && r->store) {
      po.Check();
      codebook = CodebookFromCache(*r, a->vlad);
    }
    const PipelineResult res = RunPipeline(*r, *q, *matcher, po, codebook ? &codebook->vlad : nullptr);
    std::vector<QueryMatch> rows;
    int misses = 0;
    for (size_t i = 0; i < res.matches.size(); ++i) {
      const auto& m = res.matches[i];
      rows.push_back({m.query, m.match, m.score, m.candidates, res.retrieved[i]});
      misses += m.match < 0;
    }
    WriteMatchesCsv(a->out, rows);
    // The resolved configuration next to the output.
    YAML::Emitter e;
    e << YAML::BeginMap;
    e << YAML::Key << "reference" << YAML::Value << r->source.Describe();
    e << YAML::Key << "query" << YAML::Value << q->source.Describe();
    if (!ref.is_seq2single()) {
      e << YAML::Key << "dataset" << YAML::Value << a->dataset;
      a->traverses.Emit(e);
    }
    e << YAML::Key << "features" << YAML::Value << lo.features.ConfigString();
    e << YAML::Key << "global" << YAML::Value << (res.global_source == "vlad" ? a->vlad.ConfigString() : res.global_source);
    if (res.global_source == "vlad") {
      e << YAML::Key << "vlad_codebook" << YAML::Value << (codebook ? codebook->entry.string() : "learnt (not cached)");
      e << YAML::Key << "vlad_codebook_cache" << YAML::Value << (!codebook ? "none" : codebook->hit ? "hit" : "built");
    }
    e << YAML::Key << "matcher" << YAML::Value << matcher->ConfigString();
    e << YAML::Key << "top_n" << YAML::Value << a->top_n;
    e << YAML::Key << "reference_depth" << YAML::Value
      << (r->match.has_depth() ? "yes" : a->no_depth ? "no (--no-depth: no depth filter)" : "no (none in the reference: no depth filter)");
    if (!r->warnings.empty() || !q->warnings.empty()) {
      e << YAML::Key << "warnings" << YAML::Value << YAML::BeginSeq;
      for (const auto* t : {r.get(), q.get()})
        for (const auto& w : t->warnings) e << w;
      e << YAML::EndSeq;
    }
    e << YAML::EndMap;
    std::filesystem::path cfg = std::filesystem::path(a->out);
    cfg.replace_extension(".yaml");
    WriteFileAtomic(cfg, std::string(e.c_str()) + "\n");
    std::cout << res.matches.size() << " queries matched against " << r->match.num_frames()
              << " references (" << misses << " misses) -> " << a->out << "\n";
  });
}

}  // namespace janus::apps
