#include "matcher/place_matcher.h"

#include <cmath>
#include <map>
#include <mutex>

#include "core/dataset.h"
#include "core/error.h"
#include "core/options.h"
#include "matcher/parallel.h"
#include "matcher/seq2single.h"

namespace janus {

void ComputeAllKeypoints(MatchTraverse* t, int threads) {
  t->keypoints.assign(t->tensors.size(), FrameKeypoints());
  ParallelFor(static_cast<long>(t->tensors.size()), threads,
              [&](long f) { t->keypoints[f] = ComputeKeypoints(t->tensors[f]); });
}

void CheckCompatible(const MatchTraverse& ref, const MatchTraverse& query) {
  if (ref.tensors.empty()) JANUS_INPUT_ERROR(ref.name << ": the reference has no frames");
  if (query.tensors.empty()) JANUS_INPUT_ERROR(query.name << ": the query has no frames");
  const TensorView& first = ref.tensors[0];
  for (const MatchTraverse* t : {&ref, &query})
    for (size_t f = 0; f < t->tensors.size(); ++f)
      CheckSameShape(first, t->tensors[f], t->name + " frame " + std::to_string(f));
  for (const MatchTraverse* t : {&ref, &query}) {
    if (t->keypoints.size() != t->tensors.size())
      JANUS_INPUT_ERROR(t->name << ": keypoints of " << t->keypoints.size() << " frames for "
                                << t->tensors.size() << " tensors");
    if (t->has_depth()) {
      if (t->keypoint_depth_m.size() != t->tensors.size())
        JANUS_INPUT_ERROR(t->name << ": depth for " << t->keypoint_depth_m.size()
                                  << " frames, expected " << t->tensors.size());
      for (size_t f = 0; f < t->keypoint_depth_m.size(); ++f)
        if (static_cast<int>(t->keypoint_depth_m[f].size()) != first.KeypointChannels())
          JANUS_INPUT_ERROR(t->name << " frame " << f << ": " << t->keypoint_depth_m[f].size()
                                    << " keypoint depths, expected one per keypoint, "
                                    << first.KeypointChannels());
    }
  }
}

namespace {

std::map<std::string, PlaceMatcherFactory>& Registry() {
  static std::map<std::string, PlaceMatcherFactory> registry;
  return registry;
}
std::map<std::string, std::string>& Aliases() {
  static std::map<std::string, std::string> aliases;
  return aliases;
}
std::map<std::string, SequenceMatcherFactory>& SequenceRegistry() {
  static std::map<std::string, SequenceMatcherFactory> registry;
  return registry;
}
std::mutex& RegistryMutex() {
  static std::mutex m;
  return m;
}

void RegisterBuiltinPlaceMatchers() {
  static std::once_flag once;
  std::call_once(once, [] {
    Registry()["seq2single"] = [](YamlMap* map) -> std::unique_ptr<PlaceMatcher> {
      Seq2SingleOptions o;
      if (map) {
        ReadSeq2SingleOptions(*map, &o);
      } else {
        o.Check();
      }
      return std::make_unique<Seq2SingleMatcher>(o);
    };
    SequenceRegistry()["seq2single"] = [](const SequenceCell& cell) -> std::unique_ptr<PlaceMatcher> {
      return std::make_unique<Seq2SingleMatcher>(Seq2SingleOptionsOf(cell));
    };
  });
}

}  // namespace

std::string SequenceAnchorName(SequenceAnchor anchor) {
  switch (anchor) {
    case SequenceAnchor::kStart: return "start";
    case SequenceAnchor::kEnd: return "end";
    case SequenceAnchor::kCentre: break;
  }
  return "centre";
}

bool ParseSequenceAnchor(const std::string& name, SequenceAnchor* anchor) {
  for (SequenceAnchor a : {SequenceAnchor::kCentre, SequenceAnchor::kStart, SequenceAnchor::kEnd})
    if (name == SequenceAnchorName(a)) {
      *anchor = a;
      return true;
    }
  return false;
}

void RegisterPlaceMatcher(const std::string& name, PlaceMatcherFactory factory) {
  RegisterBuiltinPlaceMatchers();
  std::lock_guard<std::mutex> lock(RegistryMutex());
  Registry()[name] = std::move(factory);
}

void RegisterSequenceMatcher(const std::string& name, SequenceMatcherFactory factory) {
  RegisterBuiltinPlaceMatchers();
  std::lock_guard<std::mutex> lock(RegistryMutex());
  SequenceRegistry()[name] = std::move(factory);
}

std::unique_ptr<PlaceMatcher> CreateSequenceMatcher(const std::string& name, const SequenceCell& cell) {
  const std::string canonical = CanonicalPlaceMatcherName(name);
  SequenceMatcherFactory factory;
  {
    std::lock_guard<std::mutex> lock(RegistryMutex());
    auto it = SequenceRegistry().find(canonical);
    if (it == SequenceRegistry().end())
      JANUS_INPUT_ERROR("place matcher '" << name << "' is not evaluated over a d x l x s grid");
    factory = it->second;
  }
  return factory(cell);
}

bool IsSequenceMatcher(const std::string& name) {
  return CreatePlaceMatcher(name)->Capabilities().uses_sequence;
}

bool IsRetrievalMatcher(const std::string& name) {
  return CreatePlaceMatcher(name)->Capabilities().is_retrieval;
}

std::vector<std::string> PlaceMatcherNames() {
  RegisterBuiltinPlaceMatchers();
  std::lock_guard<std::mutex> lock(RegistryMutex());
  std::vector<std::string> names;
  for (const auto& [n, f] : Registry()) names.push_back(n);
  return names;
}

void RegisterPlaceMatcherAlias(const std::string& alias, const std::string& name) {
  RegisterBuiltinPlaceMatchers();
  std::lock_guard<std::mutex> lock(RegistryMutex());
  Aliases()[alias] = name;
}

std::string CanonicalPlaceMatcherName(const std::string& name) {
  RegisterBuiltinPlaceMatchers();
  std::lock_guard<std::mutex> lock(RegistryMutex());
  auto it = Aliases().find(name);
  return it == Aliases().end() ? name : it->second;
}

std::string PlaceMatcherCapabilities::Describe() const {
  std::string s;
  auto add = [&](const char* t) { s += (s.empty() ? "" : "; ") + std::string(t); };
  add(needs_labels ? "needs label maps" : "no labels needed");
  if (uses_depth) add("depth filter d if the reference has depth");
  if (uses_sequence) add("sequence l, s");
  if (is_retrieval) add("the retrieval's own ranking");
  return s;
}

std::string PlaceMatcherHelp() {
  std::string s;
  for (const auto& name : PlaceMatcherNames()) {
    const auto caps = CreatePlaceMatcher(name)->Capabilities();
    s += "  " + name + ": " + caps.summary + (caps.summary.empty() ? "" : " ") + "[" + caps.Describe() + "]\n";
  }
  std::map<std::string, std::string> aliases;
  {
    std::lock_guard<std::mutex> lock(RegistryMutex());
    aliases = Aliases();
  }
  for (const auto& [alias, name] : aliases) s += "  " + alias + ": old name of " + name + "\n";
  return s;
}

namespace {
std::string WithoutLabels() {
  std::string s;
  for (const auto& name : PlaceMatcherNames())
    if (!CreatePlaceMatcher(name)->Capabilities().needs_labels) s += (s.empty() ? "" : ", ") + name;
  return s;
}
}  // namespace

void CheckCapabilities(const PlaceMatcher& matcher, const Dataset* ds, const std::string& ref_traverse,
                       const std::string& ref_camera, const std::string& query_traverse,
                       const std::string& query_camera) {
  const PlaceMatcherCapabilities caps = matcher.Capabilities();
  if (!caps.needs_labels) return;
  if (!ds)
    JANUS_INPUT_ERROR("place matcher '" << matcher.Name()
                                        << "' needs label maps, which seq2single folders (--ref/--query) "
                                           "do not have; use a dataset with labels/ or another matcher");
  for (const auto& [t, c] : {std::pair(ref_traverse, ref_camera), std::pair(query_traverse, query_camera)})
    if (!ds->HasLabels(t, c))
      JANUS_INPUT_ERROR((ds->root() / t / c / "labels").string()
                        << ": place matcher '" << matcher.Name() << "' needs label maps of traverse '" << t
                        << "' camera '" << c << "' (missing; imported images have none); "
                        << "matchers that need no labels: " << WithoutLabels());
}

std::unique_ptr<PlaceMatcher> CreatePlaceMatcher(const std::string& requested, YamlMap* options) {
  RegisterBuiltinPlaceMatchers();
  const std::string name = CanonicalPlaceMatcherName(requested);
  PlaceMatcherFactory factory;
  {
    std::lock_guard<std::mutex> lock(RegistryMutex());
    auto it = Registry().find(name);
    if (it != Registry().end()) factory = it->second;
  }
  if (!factory) {
    const auto names = PlaceMatcherNames();
    const std::string dym = DidYouMean(name, names);
    std::string all;
    for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
    JANUS_INPUT_ERROR("unknown place matcher '" << name << "'"
                                                << (dym.empty() ? "" : " (did you mean '" + dym + "'?)")
                                                << "; known: " << all);
  }
  return factory(options);
}

MatchResult Decide(int query, const std::vector<int>& candidates, const std::vector<double>& scores) {
  JANUS_CHECK(candidates.size() == scores.size());
  MatchResult r;
  r.query = query;
  r.candidates = candidates;
  r.scores = scores;
  for (size_t i = 0; i < scores.size(); ++i)
    if (std::isfinite(scores[i]) && scores[i] < r.score) {
      r.score = scores[i];
      r.match = candidates[i];
    }
  return r;
}

std::vector<MatchResult> MatchAll(PlaceMatcher& matcher, const MatchContext& ctx, int threads) {
  JANUS_CHECK(ctx.reference && ctx.query && ctx.retrieval);
  CheckCompatible(*ctx.reference, *ctx.query);
  const int nq = ctx.query->num_frames();
  if (static_cast<int>(ctx.retrieval->candidates.size()) != nq)
    JANUS_INPUT_ERROR(ctx.query->name << ": retrieval has " << ctx.retrieval->candidates.size()
                                      << " queries, the traverse " << nq << " frames");
  matcher.Prepare(ctx);
  std::vector<MatchResult> results(nq);
  ParallelFor(nq, threads, [&](long q) {
    const auto& cand = ctx.retrieval->candidates[q];
    results[q] = Decide(static_cast<int>(q), cand, matcher.Score(static_cast<int>(q), cand));
  });
  return results;
}

}  // namespace janus
