#include "experiments/sweep_spec.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/format.h"
#include "core/options.h"
#include "core/safe_path.h"
#include "matcher/baselines/baselines.h"
#include "matcher/place_matcher.h"
#include "matcher/seq2single.h"

namespace fs = std::filesystem;

namespace janus::experiments {

std::vector<std::string> SweepMethods() {
  static const bool registered = [] {
    RegisterBaselinePlaceMatchers();  // vlad_top1 (alias netvlad_top1), lostx, lostx_no_layout, seq2single+layout
    return true;
  }();
  (void)registered;
  return PlaceMatcherNames();
}

namespace {

template <typename T>
bool AllOf(const std::vector<T>& v, bool (*pred)(T)) {
  return std::all_of(v.begin(), v.end(), pred);
}
bool Positive(double x) { return x > 0; }
bool NonNegative(double x) { return x >= 0; }
bool AtLeastOne(int x) { return x >= 1; }

template <typename T>
bool Unique(const std::vector<T>& v) {
  return std::set<T>(v.begin(), v.end()).size() == v.size();
}

bool KnownMethods(const std::vector<std::string>& methods) {
  const auto known = SweepMethods();
  for (const auto& m : methods)  // Aliases (netvlad_top1) count as their matcher.
    if (std::find(known.begin(), known.end(), CanonicalPlaceMatcherName(m)) == known.end()) return false;
  return true;
}

TraverseCamera ReadTraverseCamera(YamlMap map) {
  TraverseCamera tc;
  map.Require("traverse", &tc.traverse);
  map.Require("camera", &tc.camera);
  map.Finish();
  return tc;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

namespace {
// Bounds of what a sweep may ask for (100 000 radii once ran for minutes).
constexpr size_t kMaxAxisValues = 1000;   // Entries of each list axis.
constexpr double kMaxRadiusM = 100000;    // Largest radius, metres.
constexpr double kMaxDepthM = 1e6;        // Largest depth threshold, metres.

void CheckName(const std::string& field, const std::string& value) {
  if (!IsSafeName(value)) throw OptionViolation("SweepSpec", field, value, kSafeNameConstraint);
}
}  // namespace

void SweepSpec::Check() const {
  JANUS_CHECK_OPTION(SweepSpec, name, !name.empty());
  JANUS_CHECK_OPTION(SweepSpec, dataset, dataset.empty() != world.empty());
  JANUS_CHECK_OPTION(SweepSpec, world_key, world_key.empty() || !world.empty());
  if (world_values.empty() != world_key.empty())
    throw OptionViolation("SweepSpec", "world_values", std::to_string(world_values.size()) + " values",
                          "at least one value exactly when world_key is given");
  if (world_values.size() > kMaxAxisValues)
    throw OptionViolation("SweepSpec", "world_values", std::to_string(world_values.size()) + " values",
                          "at most " + std::to_string(kMaxAxisValues) + " values");
  {
    // A dotted key of plain names: it becomes part of folder names and a result column.
    bool ok = world_key.empty() || (world_key.front() != '.' && world_key.back() != '.' &&
                                    world_key.find("..") == std::string::npos);
    for (char c : world_key)
      ok = ok && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.');
    if (!ok)
      throw OptionViolation("SweepSpec", "world_key", world_key,
                            "dotted lower-case names of the world YAML, e.g. density.facade_colour_spread");
    for (size_t i = 0; i < world_values.size(); ++i) {
      if (!std::isfinite(world_values[i]))
        throw OptionViolation("SweepSpec", "world_values", internal::OptionValueString(world_values[i]),
                              "finite numbers");
      for (size_t j = 0; j < i; ++j)
        if (ShortestDouble(world_values[i]) == ShortestDouble(world_values[j]))
          throw OptionViolation("SweepSpec", "world_values", ShortestDouble(world_values[i]),
                                "each value once");
    }
  }
  // Names become folders and figure titles: plain safe names only.
  CheckName("name", name);
  CheckName("reference", reference.traverse);
  CheckName("reference", reference.camera);
  for (const auto& q : queries) {
    CheckName("queries", q.traverse);
    CheckName("queries", q.camera);
  }
  for (const auto& s : depth_sources) CheckName("depth_sources", s.name);
  JANUS_CHECK_OPTION(SweepSpec, radius_m, radius_m <= kMaxRadiusM);
  JANUS_CHECK_OPTION(SweepSpec, top_n, top_n <= 10000);
  for (const auto& [field, size] :
       {std::pair<const char*, size_t>{"depth_threshold_m", depth_threshold_m.size()},
        {"seq_len", seq_len.size()},
        {"frame_skip", frame_skip.size()},
        {"radii_m", radii_m.size()},
        {"depth_sources", depth_sources.size()},
        {"queries", queries.size()}})
    if (size > kMaxAxisValues)
      throw OptionViolation("SweepSpec", field, std::to_string(size) + " values",
                            "at most " + std::to_string(kMaxAxisValues) + " values");
  for (double r : radii_m)
    if (r > kMaxRadiusM)
      throw OptionViolation("SweepSpec", "radii_m", internal::OptionValueString(r),
                            "radii_m <= 100000");
  for (double d : depth_threshold_m)
    if (d > kMaxDepthM)
      throw OptionViolation("SweepSpec", "depth_threshold_m", internal::OptionValueString(d),
                            "depth_threshold_m <= 1e6");
  for (int l : seq_len)
    if (l > kMaxSeqLen)
      throw OptionViolation("SweepSpec", "seq_len", std::to_string(l),
                            "seq_len <= " + std::to_string(kMaxSeqLen));
  for (int s : frame_skip)
    if (s > kMaxFrameSkip)
      throw OptionViolation("SweepSpec", "frame_skip", std::to_string(s),
                            "frame_skip <= " + std::to_string(kMaxFrameSkip));
  if (queries.empty()) throw OptionViolation("SweepSpec", "queries", "[]", "at least one query");
  JANUS_CHECK_OPTION(SweepSpec, top_n, top_n >= 1);
  JANUS_CHECK_OPTION(SweepSpec, radius_m, radius_m >= 0);
  JANUS_CHECK_OPTION(SweepSpec, threads, threads >= 0);
  CheckGlobalWeight("SweepSpec", global_weight);
  if (!(AllOf<double>(depth_threshold_m, Positive) && !depth_threshold_m.empty()))
    throw OptionViolation("SweepSpec", "depth_threshold_m", "[...]",
                          "a non-empty list of values > 0");
  if (!(AllOf<int>(seq_len, AtLeastOne) && !seq_len.empty()))
    throw OptionViolation("SweepSpec", "seq_len", "[...]", "a non-empty list of values >= 1");
  if (!(AllOf<int>(frame_skip, AtLeastOne) && !frame_skip.empty()))
    throw OptionViolation("SweepSpec", "frame_skip", "[...]", "a non-empty list of values >= 1");
  if (!(AllOf<double>(radii_m, NonNegative) && !radii_m.empty()))
    throw OptionViolation("SweepSpec", "radii_m", "[...]", "a non-empty list of values >= 0");
  if (!Unique(depth_threshold_m) || !Unique(seq_len) || !Unique(frame_skip))
    throw OptionViolation("SweepSpec", "depth_threshold_m", "[...]",
                          "axis values (depth_threshold_m, seq_len, frame_skip) are unique");
  if (methods.empty() || !KnownMethods(methods))
    throw OptionViolation("SweepSpec", "methods", "[" + Join(methods) + "]",
                          "each method one of " + Join(SweepMethods()));
  if (depth_sources.empty())
    throw OptionViolation("SweepSpec", "depth_sources", "[]", "at least one depth source");
  std::set<std::string> names;
  for (const auto& s : depth_sources) {
    if (!names.insert(s.name).second)
      throw OptionViolation("SweepSpec", "depth_sources", s.name, "depth source names are unique");
    s.options.Check();
  }
  features.Check();
  vlad.Check();
  JANUS_CHECK_OPTION(SweepSpec, retrieval, retrieval == "auto" || retrieval == "vlad" || retrieval == "learned");
  if (retrieval == "learned" && features.type != "learned")
    throw OptionViolation("SweepSpec", "retrieval", retrieval, "retrieval learned needs features of type learned");
}

std::string SweepSpec::ResolvedRetrieval() const {
  if (retrieval == "auto") return features.type == "learned" ? "learned" : "vlad";
  return retrieval;
}

std::string SweepSpec::Describe() const {
  std::ostringstream s;
  s << "reference=" << reference.traverse << "/" << reference.camera << ";features="
    << features.ConfigString() << ";vlad=" << vlad.ConfigString() << ";top_n=" << top_n
    << (ResolvedRetrieval() == "learned" ? ";retrieval=learned" : "")
    << ";cell_centre=" << sample_cell_centre;
  // The default adds nothing, so the keys of existing results stay valid.
  if (sequence_anchor != SequenceAnchor::kCentre) s << ";anchor=" << SequenceAnchorName(sequence_anchor);
  if (global_weight != 0) s << ";global_weight=" << ShortestDouble(global_weight);
  return s.str();
}

void CheckSweepOutput(const SweepSpec& spec) {
  const std::string where =
      "sweep '" + spec.name + "'" +
      (spec.source_file.empty() ? std::string() : " (" + spec.source_file.string() + ")");
  CheckOutputFolder(spec.output, where, "output folder", /*from_file=*/false);
  for (const char* entry : {"units", "figures", "qualitative", "slurm", "results.sqlite",
                            "results.csv", "index.html", "sweep.resolved.yaml", "dataset", "worlds",
                            "world.yaml"})
    CheckInside(spec.output, spec.output / entry, where + ": " + entry + " of the output folder");
}

SweepSpec LoadSweepSpec(const fs::path& path) {
  YamlMap map(LoadYamlFile(path), path.string());
  SweepSpec spec;
  spec.source_file = path;
  std::string dataset, output;
  map.Require("name", &spec.name);
  std::string world;
  map.Get("world", &world);
  if (map.Has("world") && map.Has("dataset"))
    map.Fail("world", "give either 'dataset' (an existing dataset) or 'world' (a world YAML the sweep "
                      "generates its dataset from), not both");
  if (map.Has("world")) {
    if (world.empty()) map.Fail("world", "must name a world YAML, got ''");
    spec.world = world;
  } else {
    map.Require("dataset", &dataset);
  }
  if (map.Has("world_axis")) {
    if (world.empty()) map.Fail("world_axis", "needs 'world': the world YAML whose key it varies");
    YamlMap a = map.Child("world_axis");
    a.Require("key", &spec.world_key);
    a.Require("values", &spec.world_values);
    a.Finish();
    if (spec.world_values.empty()) a.Fail("values", "at least one value");
  }
  map.Get("output", &output);
  spec.dataset = dataset;
  spec.output = output.empty() ? fs::path("out/sweeps") / spec.name : fs::path(output);
  // A path from a file: no '..' and not a file, FIFO or device (core/safe_path.h); what a
  // sweep writes inside it must stay inside (CheckSweepOutput).
  if (map.Has("output"))
    CheckOutputFolder(output, map.Where("output") + ": key 'output'", "output folder",
                      /*from_file=*/true);
  if (!map.Has("world") && dataset.empty())
    map.Fail("dataset", "must name an existing dataset folder, got ''");
  if (map.Has("reference")) spec.reference = ReadTraverseCamera(map.Child("reference"));
  {
    YAML::Node q = map.Raw("queries");
    if (!q || !q.IsSequence()) map.Fail("queries", "required: a list of {traverse, camera}");
    for (size_t i = 0; i < q.size(); ++i)
      spec.queries.push_back(ReadTraverseCamera(
          YamlMap(q[i], path.string(), "queries[" + std::to_string(i) + "]")));
  }
  {
    YamlMap f = map.Child("features");
    ReadFeatureExtractorOptions(f, &spec.features, /*paths_relative_to_file=*/false);
    f.Finish();
  }
  {
    YamlMap v = map.Child("vlad");
    GetYamlFields(&v, &spec.vlad);
    v.Finish();
    CheckAt(v, [&] { spec.vlad.Check(); });
  }
  map.Get("retrieval", &spec.retrieval);
  map.Get("top_n", &spec.top_n);
  map.Get("methods", &spec.methods);
  {
    YAML::Node ds = map.Raw("depth_sources");
    if (ds && !ds.IsNull()) {
      if (!ds.IsSequence()) map.Fail("depth_sources", "expected a list of depth sources");
      for (size_t i = 0; i < ds.size(); ++i) {
        YamlMap m(ds[i], path.string(), "depth_sources[" + std::to_string(i) + "]");
        NamedDepthSource s;
        m.Require("name", &s.name);
        // What a noise_sweep gives its sources (sweep.resolved.yaml writes them back this way).
        m.Get("noise_model", &s.noise_model);
        m.Get("noise_severity", &s.noise_severity);
        ReadDepthSourceOptions(&m, &s.options);
        m.Finish();
        CheckAt(m, [&] { s.options.Check(); });
        spec.depth_sources.push_back(s);
      }
    }
  }
  if (map.Has("noise_sweep")) {
    YamlMap n = map.Child("noise_sweep");
    std::string model = "multiplicative_gaussian", base = "gt";
    std::vector<double> severities;
    unsigned long long seed = 0;
    n.Get("model", &model);
    n.Require("severities", &severities);
    n.Get("seed", &seed);
    n.Finish();
    for (double sev : severities) {
      NamedDepthSource s;
      s.options.type = "noisy";
      s.options.noisy.seed = seed;
      DepthNoiseModelOptions m;
      m.type = model;
      m.severity = sev;
      s.options.noisy.models = {m};
      s.noise_model = model;
      s.noise_severity = sev;
      std::ostringstream name;
      name << model << "_" << sev;
      s.name = name.str();
      CheckAt(n, [&] {
        try {
          s.options.Check();
        } catch (const OptionViolation& v) {
          throw OptionViolation("SweepSpec", "severities", std::to_string(sev), v.what());
        }
      });
      spec.depth_sources.push_back(s);
    }
  }
  if (spec.depth_sources.empty()) spec.depth_sources.push_back({"gt", 0, "", {}});
  map.Get("depth_threshold_m", &spec.depth_threshold_m);
  map.Get("seq_len", &spec.seq_len);
  map.Get("frame_skip", &spec.frame_skip);
  GetSequenceAnchor(map, "sequence_anchor", &spec.sequence_anchor);
  map.Get("global_weight", &spec.global_weight);
  map.Get("radius_m", &spec.radius_m);
  map.Get("radii_m", &spec.radii_m);
  map.Get("sample_cell_centre", &spec.sample_cell_centre);
  map.Get("threads", &spec.threads);
  map.Get("qualitative", &spec.qualitative);
  map.Finish();
  CheckAt(map, [&] { spec.Check(); });
  return spec;
}

}  // namespace janus::experiments
