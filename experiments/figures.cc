#include "experiments/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "analysis/metrics.h"
#include "analysis/report/html_report.h"
#include "analysis/report/plot.h"
#include "core/format.h"
#include "core/io.h"
#include "core/options.h"
#include "matcher/baselines/baselines.h"

namespace fs = std::filesystem;

namespace janus::experiments {
namespace {

using Params = std::map<std::string, std::string>;

// The name a method's results are stored under (the runner stores matcher->Name():
// netvlad_top1 is an alias of vlad_top1).
std::string MethodName(const std::string& method) {
  RegisterBaselinePlaceMatchers();
  return CanonicalPlaceMatcherName(method);
}

std::string Fixed(double v, int digits = 3) {
  if (std::isnan(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string Get(const Params& p, const std::string& k) {
  const auto it = p.find(k);
  return it == p.end() ? "" : it->second;
}

// Index of rows by (params, metric).
class RowIndex {
 public:
  explicit RowIndex(const std::vector<ResultRow>& rows) : rows_(rows) {}
  // Value of `metric` for the first row whose params hold all of `match` (FindValue).
  double Value(const Params& match, const std::string& metric) const { return FindValue(rows_, match, metric); }
  std::vector<std::string> Distinct(const std::string& key,
                                    const std::function<bool(const ResultRow&)>& pred) const {
    std::set<std::string> s;
    for (const auto& r : rows_)
      if (pred(r) && r.params.count(key)) s.insert(r.params.at(key));
    std::vector<std::string> v(s.begin(), s.end());
    std::sort(v.begin(), v.end(), [](const std::string& a, const std::string& b) {
      char* ea = nullptr;
      char* eb = nullptr;
      const double da = std::strtod(a.c_str(), &ea), db = std::strtod(b.c_str(), &eb);
      if (*ea == '\0' && *eb == '\0' && !a.empty() && !b.empty()) return da < db;
      return a < b;
    });
    return v;
  }

 private:
  const std::vector<ResultRow>& rows_;
};

std::string Slug(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '.') c = '_';
  return s;
}

// A method's name in figures and tables: a retrieval matcher (vlad_top1) is the retrieval's
// top-1, with learned retrieval the learned head's.
std::string MethodLabel(const SweepSpec& spec, const std::string& method) {
  const std::string m = MethodName(method);
  if (m == "seq2single" && spec.global_weight != 0)
    return "seq2single with global term g=" + ShortestDouble(spec.global_weight);
  return IsRetrievalMatcher(m) && spec.ResolvedRetrieval() == "learned" ? "learned global top-1 (" + m + ")" : m;
}

}  // namespace

std::string ResolvedSweepYaml(const SweepSpec& spec) {
  // A sweep YAML that LoadSweepSpec reads back into the same units (tested): every option
  // written out, the cache keys of the stages as comments.
  YAML::Emitter e;
  e << YAML::Comment("janus sweep, resolved: every option written out; `janus sweep` or `janus report` read it back");
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << spec.name;
  if (spec.world.empty()) {
    e << YAML::Key << "dataset" << YAML::Value << fs::absolute(spec.dataset).string();
  } else {
    e << YAML::Key << "world" << YAML::Value << fs::absolute(spec.world).string();
    if (!spec.world_key.empty()) {
      e << YAML::Key << "world_axis" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "key"
        << YAML::Value << spec.world_key << YAML::Key << "values" << YAML::Value << YAML::Flow
        << YAML::BeginSeq;
      for (double v : spec.world_values) e << ShortestDouble(v);
      e << YAML::EndSeq << YAML::EndMap;
    }
  }
  e << YAML::Key << "output" << YAML::Value << spec.output.string();
  e << YAML::Key << "reference" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
    << "traverse" << YAML::Value << spec.reference.traverse << YAML::Key << "camera"
    << YAML::Value << spec.reference.camera << YAML::EndMap;
  e << YAML::Key << "queries" << YAML::Value << YAML::BeginSeq;
  for (const auto& q : spec.queries)
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "traverse" << YAML::Value << q.traverse
      << YAML::Key << "camera" << YAML::Value << q.camera << YAML::EndMap;
  e << YAML::EndSeq;
  e << YAML::Key << "features" << YAML::Value;
  EmitFeatureExtractorOptions(e, spec.features);
  e << YAML::Comment("key: " + spec.features.ConfigString());
  e << YAML::Key << "vlad" << YAML::Value << YAML::BeginMap;
  EmitYamlFields(e, spec.vlad);
  e << YAML::EndMap << YAML::Comment("key: " + spec.vlad.ConfigString());
  e << YAML::Key << "retrieval" << YAML::Value << spec.retrieval;
  e << YAML::Key << "top_n" << YAML::Value << spec.top_n;
  e << YAML::Key << "methods" << YAML::Value << YAML::Flow << spec.methods;
  // Every source one by one (a noise_sweep's with the noise_model / noise_severity it gave
  // them, which name their results), so the order and the units stay.
  e << YAML::Key << "depth_sources" << YAML::Value << YAML::BeginSeq;
  for (const NamedDepthSource& s : spec.depth_sources) {
    e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << s.name;
    if (!s.noise_model.empty())
      e << YAML::Key << "noise_model" << YAML::Value << s.noise_model << YAML::Key << "noise_severity"
        << YAML::Value << s.noise_severity;
    EmitDepthSourceOptions(e, s.options);
    e << YAML::EndMap << YAML::Comment("key: " + s.options.Describe());
  }
  e << YAML::EndSeq;
  e << YAML::Key << "depth_threshold_m" << YAML::Value << YAML::Flow << spec.depth_threshold_m;
  e << YAML::Key << "seq_len" << YAML::Value << YAML::Flow << spec.seq_len;
  e << YAML::Key << "frame_skip" << YAML::Value << YAML::Flow << spec.frame_skip;
  e << YAML::Key << "sequence_anchor" << YAML::Value << SequenceAnchorName(spec.sequence_anchor);
  e << YAML::Key << "global_weight" << YAML::Value << spec.global_weight;
  e << YAML::Key << "radius_m" << YAML::Value << spec.radius_m;
  e << YAML::Key << "radii_m" << YAML::Value << YAML::Flow << spec.radii_m;
  e << YAML::Key << "sample_cell_centre" << YAML::Value << spec.sample_cell_centre;
  e << YAML::Key << "threads" << YAML::Value << spec.threads;
  e << YAML::Key << "qualitative" << YAML::Value << spec.qualitative;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

// " (chance 0.073)": the chance level of a query's recall metric, "" when not in the results.
std::string ChanceNote(const RowIndex& index, const TraverseCamera& q, const std::string& metric) {
  const double c = index.Value({{"method", "chance"}, {"query_traverse", q.traverse}, {"query_camera", q.camera}}, metric);
  return std::isnan(c) ? "" : " (chance " + Fixed(c) + ")";
}

// "[0.272, 0.401]": the 95 % Wilson interval (analysis/metrics.h) of a recall measured on the
// matched row's queries; "-" where the results do not count queries (chance is an expectation
// over random draws, not a measurement).
std::string IntervalNote(const RowIndex& index, const Params& match, double recall) {
  const double n = index.Value(match, "queries");
  return std::isnan(n) ? "-" : WilsonIntervalText(recall, static_cast<int>(n));
}

fs::path WriteSweepReport(const SweepSpec& spec, const std::vector<ResultRow>& rows,
                          const std::vector<StageTiming>& timings) {
  CheckSweepOutput(spec);
  RegisterBaselinePlaceMatchers();  // IsSequenceMatcher asks the registry.
  const fs::path out = spec.output;
  const fs::path fig = out / "figures";
  fs::create_directories(fig);
  WriteFileAtomic(out / "sweep.resolved.yaml", ResolvedSweepYaml(spec));
  RowIndex index(rows);
  HtmlReport report("janus sweep: " + spec.name);
  report.Paragraph("Reference " + spec.reference.traverse + "/" + spec.reference.camera +
                   "; " + std::to_string(spec.queries.size()) + " query traverse(s); top-" +
                   std::to_string(spec.top_n) + " from " +
                   (spec.ResolvedRetrieval() == "learned" ? std::string("the learned global descriptor")
                                                          : std::string("VLAD")) +
                   " (features " + spec.features.type + "); recall is the fraction of all "
                   "queries (misses count as failures) whose match lies within the radius of "
                   "the ground-truth reference frame (nearest by position).");
  const std::string grid_metric = RecallMetric(spec.radius_m);
  const bool small_grid =
      spec.depth_threshold_m.size() * spec.seq_len.size() * spec.frame_skip.size() <= 6;
  const auto& sources = spec.depth_sources;

  // 1. Recall vs radius, per query traverse.
  report.Section("Recall vs localisation radius");
  std::vector<std::vector<std::string>> best_rows;
  for (const auto& q : spec.queries) {
    LinePlot plot;
    std::vector<Params> series_params;  // What each series was read with, for its query count.
    plot.title = "recall vs radius: query " + q.traverse + "/" + q.camera;
    plot.xlabel = "localisation radius (m)";
    plot.ylabel = "recall";
    auto add = [&](const std::string& title, Params match) {
      match["query_traverse"] = q.traverse;
      match["query_camera"] = q.camera;
      Series s;
      s.title = title;
      for (double r : spec.radii_m) {
        s.x.push_back(r);
        s.y.push_back(index.Value(match, RecallMetric(r)));
      }
      plot.series.push_back(s);
      series_params.push_back(match);
    };
    for (const auto& m : spec.methods) {
      if (IsSequenceMatcher(m)) continue;  // Their cells below.
      add(MethodLabel(spec, m), {{"method", MethodName(m)}});
    }
    // The chance level (a reference frame drawn at random), whenever the results have it.
    if (!std::isnan(index.Value({{"method", "chance"}, {"query_traverse", q.traverse},
                                 {"query_camera", q.camera}}, grid_metric)))
      add("chance (random reference frame)", {{"method", "chance"}});
    for (const std::string& method : spec.methods) {
      if (!IsSequenceMatcher(method)) continue;
      const std::string m = MethodName(method);
      for (const auto& src : sources) {
        if (small_grid) {
          for (double d : spec.depth_threshold_m)
            for (int l : spec.seq_len)
              for (int sk : spec.frame_skip) {
                std::string title = MethodLabel(spec, m) + " l=" + std::to_string(l) + " d=" + ShortestDouble(d);
                if (spec.frame_skip.size() > 1) title += " skip=" + std::to_string(sk);
                if (sources.size() > 1) title += " (" + src.name + ")";
                add(title, {{"method", m}, {"depth_source", src.name}, {"d", ShortestDouble(d)},
                            {"l", std::to_string(l)}, {"skip", std::to_string(sk)}});
              }
        } else {
          // The best cell at the grid radius.
          double best = -1;
          Params best_match;
          for (double d : spec.depth_threshold_m)
            for (int l : spec.seq_len)
              for (int sk : spec.frame_skip) {
                Params mm = {{"method", m}, {"depth_source", src.name}, {"d", ShortestDouble(d)},
                             {"l", std::to_string(l)}, {"skip", std::to_string(sk)},
                             {"query_traverse", q.traverse}, {"query_camera", q.camera}};
                const double v = index.Value(mm, grid_metric);
                if (v > best) {
                  best = v;
                  best_match = mm;
                }
              }
          if (best >= 0)
            add(MethodLabel(spec, m) + " best (l=" + best_match["l"] + ", d=" + best_match["d"] + ", skip=" +
                    best_match["skip"] + ", " + src.name + ")",
                best_match);
        }
      }
    }
    const std::string stem = "recall_radius_" + Slug(q.traverse + "_" + q.camera);
    PlotLines(plot, fig / stem);
    report.Figure(out, "figures/" + stem, plot.title);
    for (size_t k = 0; k < plot.series.size(); ++k) {
      const Series& s = plot.series[k];
      double at = std::nan("");
      for (size_t i = 0; i < s.x.size(); ++i)
        if (s.x[i] == spec.radius_m) at = s.y[i];
      best_rows.push_back({q.traverse, s.title, Fixed(at), IntervalNote(index, series_params[k], at)});
    }
  }
  report.Table({"query", "method / cell (chance: a random reference frame)", grid_metric,
                "95 % interval (Wilson, over the queries; a best cell's leaves out its choice)"},
               best_rows);

  // Sections 2-4 draw every sequence matcher of the sweep (seq2single's figures keep the
  // names they always had; another matcher's carry its name).
  std::vector<std::string> sequence_methods;
  for (const std::string& m : spec.methods)
    if (IsSequenceMatcher(m)) sequence_methods.push_back(MethodName(m));
  auto stem_prefix = [](const std::string& m) { return m == "seq2single" ? std::string() : Slug(m) + "_"; };
  auto title_prefix = [&spec](const std::string& m) {
    if (m != "seq2single") return m + ", ";
    return spec.global_weight != 0 ? "seq2single with global term g = " + ShortestDouble(spec.global_weight) + ", "
                                   : std::string();
  };

  // 2. d x l grids per (method, query, source, skip).
  if (spec.depth_threshold_m.size() > 2 && spec.seq_len.size() > 2 && !sequence_methods.empty()) {
    report.Section("Characterisation grids: " + grid_metric + " over d x l");
    std::vector<std::vector<std::string>> table;
    for (const std::string& method : sequence_methods)
      for (const auto& q : spec.queries)
        for (const auto& src : sources)
          for (int sk : spec.frame_skip) {
            GridPlot g;
            g.title = grid_metric + ": " + title_prefix(method) + q.traverse + " vs " + spec.reference.traverse + ", " +
                      src.name + ", skip " + std::to_string(sk) + "x" + ChanceNote(index, q, grid_metric);
            g.xlabel = spec.sequence_anchor == SequenceAnchor::kCentre
                           ? "sequence length l (frames)"
                           : "sequence length l (frames, " + std::string(spec.sequence_anchor == SequenceAnchor::kStart
                                                                               ? "from the candidate on"
                                                                               : "up to the candidate") + ")";
            g.ylabel = "depth threshold d (m)";
            g.zlabel = "recall";
            for (int l : spec.seq_len) g.xtics.push_back(std::to_string(l));
            for (double d : spec.depth_threshold_m) {
              g.ytics.push_back(ShortestDouble(d));
              std::vector<double> row;
              for (int l : spec.seq_len)
                row.push_back(index.Value({{"method", method},
                                           {"query_traverse", q.traverse},
                                           {"query_camera", q.camera},
                                           {"depth_source", src.name},
                                           {"d", ShortestDouble(d)},
                                           {"l", std::to_string(l)},
                                           {"skip", std::to_string(sk)}},
                                          grid_metric));
              g.values.push_back(row);
            }
            const std::string stem =
                "grid_" + stem_prefix(method) + Slug(q.traverse + "_" + src.name + "_skip" + std::to_string(sk));
            PlotHeatmap(g, fig / (stem + "_heat"));
            PlotSurface(g, fig / (stem + "_surface"));
            report.Figure(out, "figures/" + stem + "_heat", g.title + " (best cell boxed)");
            report.Figure(out, "figures/" + stem + "_surface", g.title + " (surface)");
            const auto best = BestCell(g);
            if (best.first >= 0)
              table.push_back(
                  {title_prefix(method) + q.traverse, src.name, std::to_string(sk) + "x", g.ytics[best.first],
                   g.xtics[best.second], Fixed(g.values[best.first][best.second]),
                   IntervalNote(index,
                                {{"method", method},
                                 {"query_traverse", q.traverse},
                                 {"query_camera", q.camera},
                                 {"depth_source", src.name},
                                 {"d", g.ytics[best.first]},
                                 {"l", g.xtics[best.second]},
                                 {"skip", std::to_string(sk)}},
                                g.values[best.first][best.second]),
                   Fixed(g.values[0][0]),
                   Fixed(index.Value({{"method", "chance"}, {"query_traverse", q.traverse}, {"query_camera", q.camera}},
                                     grid_metric))});
          }
    report.Table(
        {"query", "depth source", "skip", "best d (m)", "best l", "best " + grid_metric,
         "its 95 % interval (Wilson; leaves out the choice of the best)", "d=" + ShortestDouble(spec.depth_threshold_m[0]) + ", l=" + std::to_string(spec.seq_len[0]), "chance"},
        table);
  }

  // 3. Noise severity x d.
  std::vector<const NamedDepthSource*> noisy;
  for (const auto& s : sources)
    if (!s.noise_model.empty()) noisy.push_back(&s);
  if (noisy.size() > 1 && !sequence_methods.empty()) {
    report.Section("Depth noise: " + grid_metric + " over noise severity x d");
    for (const std::string& method : sequence_methods)
      for (const auto& q : spec.queries)
        for (int l : spec.seq_len)
          for (int sk : spec.frame_skip) {
            GridPlot g;
            g.title = grid_metric + ": " + title_prefix(method) + q.traverse + ", " + noisy[0]->noise_model +
                      ", l=" + std::to_string(l) + ", skip " + std::to_string(sk) + "x" +
                      ChanceNote(index, q, grid_metric);
            g.xlabel = "noise severity (" + noisy[0]->noise_model + ")";
            g.ylabel = "depth threshold d (m)";
            g.zlabel = "recall";
            for (const auto* s : noisy) g.xtics.push_back(ShortestDouble(s->noise_severity));
            for (double d : spec.depth_threshold_m) {
              g.ytics.push_back(ShortestDouble(d));
              std::vector<double> row;
              for (const auto* s : noisy)
                row.push_back(index.Value({{"method", method},
                                           {"query_traverse", q.traverse},
                                           {"depth_source", s->name},
                                           {"d", ShortestDouble(d)},
                                           {"l", std::to_string(l)},
                                           {"skip", std::to_string(sk)}},
                                          grid_metric));
              g.values.push_back(row);
            }
            const std::string stem = "noise_" + stem_prefix(method) +
                                     Slug(q.traverse + "_l" + std::to_string(l) + "_skip" + std::to_string(sk));
            PlotHeatmap(g, fig / stem);
            report.Figure(out, "figures/" + stem, g.title);
          }
  }

  // 4. Appearance degree alpha x d.
  const auto alpha_to = index.Distinct("condition_to", [](const ResultRow& r) {
    return r.params.count("alpha") > 0;
  });
  if (!alpha_to.empty() && !sequence_methods.empty()) {
    report.Section("Appearance change: " + grid_metric + " over alpha x d");
    for (const std::string& method : sequence_methods)
      for (const auto& to : alpha_to) {
        // Query traverses of this interpolation, ordered by alpha.
        std::vector<std::pair<double, TraverseCamera>> qs;
        for (const auto& q : spec.queries) {
          for (const auto& r : rows)
            if (Get(r.params, "query_traverse") == q.traverse && Get(r.params, "condition_to") == to &&
                r.params.count("alpha")) {
              qs.push_back({std::strtod(r.params.at("alpha").c_str(), nullptr), q});
              break;
            }
        }
        // The endpoints: queries in the plain `from` (alpha 0) and `to` (alpha 1) presets.
        std::string from;
        for (const auto& r : rows)
          if (Get(r.params, "condition_to") == to) from = Get(r.params, "condition_from");
        for (const auto& q : spec.queries)
          for (const auto& r : rows)
            if (Get(r.params, "query_traverse") == q.traverse && !r.params.count("alpha")) {
              const std::string c = Get(r.params, "condition");
              if (c == from) qs.push_back({0.0, q});
              if (c == to) qs.push_back({1.0, q});
              break;
            }
        std::sort(qs.begin(), qs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        for (const auto& src : sources)
          for (int l : spec.seq_len) {
            GridPlot g;
            g.title = grid_metric + ": " + title_prefix(method) + "toward " + to + ", l=" + std::to_string(l) + ", " +
                      src.name;
            g.xlabel = "appearance change alpha";
            g.ylabel = "depth threshold d (m)";
            g.zlabel = "recall";
            for (const auto& [a, q] : qs) g.xtics.push_back(ShortestDouble(a));
            for (double d : spec.depth_threshold_m) {
              g.ytics.push_back(ShortestDouble(d));
              std::vector<double> row;
              for (const auto& [a, q] : qs)
                row.push_back(index.Value({{"method", method},
                                           {"query_traverse", q.traverse},
                                           {"depth_source", src.name},
                                           {"d", ShortestDouble(d)},
                                           {"l", std::to_string(l)},
                                           {"skip", std::to_string(spec.frame_skip[0])}},
                                          grid_metric));
              g.values.push_back(row);
            }
            const std::string stem =
                "alpha_" + stem_prefix(method) + Slug(to + "_l" + std::to_string(l) + "_" + src.name);
            PlotHeatmap(g, fig / stem);
            report.Figure(out, "figures/" + stem, g.title);
          }
      }
  }

  // 5. Retrieval recall@N: the rows of the retrieval's own matcher (vlad_top1), where the
  // sweep has one.
  const auto retrieval_method = std::find_if(spec.methods.begin(), spec.methods.end(),
                                             [](const std::string& m) { return IsRetrievalMatcher(MethodName(m)); });
  if (retrieval_method != spec.methods.end()) {
    std::vector<std::vector<std::string>> t;
    for (const auto& q : spec.queries) {
      std::vector<std::string> row = {q.traverse};
      for (int n : {1, 5, 10, 20})
        row.push_back(Fixed(index.Value({{"method", MethodName(*retrieval_method)}, {"query_traverse", q.traverse}},
                                        "recall@" + std::to_string(n))));
      t.push_back(row);
    }
    report.Section("Retrieval (" + spec.ResolvedRetrieval() + ") recall@N at " + ShortestDouble(spec.radius_m) + " m");
    report.Table({"query", "recall@1", "recall@5", "recall@10", "recall@20"}, t);
  }

  if (fs::exists(out / "qualitative")) {
    std::vector<fs::path> pngs;
    for (const auto& e : fs::directory_iterator(out / "qualitative"))
      if (e.path().extension() == ".png") pngs.push_back(e.path());
    std::sort(pngs.begin(), pngs.end());
    if (!pngs.empty()) {
      report.Section("Qualitative: the depth-filtered reference sequence of one query");
      report.Paragraph("Top: the query (keypoints yellow) and the reference sequence around its "
                       "seq2single match (kept keypoints, 0 < depth < d, green; filtered red; "
                       "the match boxed), with each frame's depth mask below. Then the local "
                       "topo-metric representation: the kept keypoints placed in 3-D from "
                       "depth and pose, coloured by frame, with the camera path (VTK).");
      for (const auto& p : pngs) report.Figure(out, "qualitative/" + p.stem().string(), p.stem().string());
    }
  }
  report.Section("Results");
  report.Paragraph("Every cell and metric: results.sqlite (table results, one row per cell and "
                   "metric, every parameter a column) and results.csv (tidy).");
  report.Section("Stage timings (this run)");
  {
    std::vector<std::vector<std::string>> t;
    for (const auto& s : timings) t.push_back({s.stage, Fixed(s.seconds, 2), std::to_string(s.items)});
    report.Table({"stage", "seconds", "items"}, t);
  }
  report.Section("Resolved configuration");
  report.Preformatted(ResolvedSweepYaml(spec));
  const fs::path html = out / "index.html";
  report.Write(html);
  return html;
}

fs::path WriteWorldSweepReport(const SweepSpec& spec, const std::vector<WorldVariant>& variants,
                               const std::vector<ResultRow>& rows) {
  CheckSweepOutput(spec);
  const fs::path fig = spec.output / "figures";
  fs::create_directories(fig);
  const std::string metric = RecallMetric(spec.radius_m);
  RegisterBaselinePlaceMatchers();  // IsSequenceMatcher asks the registry.
  HtmlReport report("janus sweep: " + spec.name + ", over " + spec.world_key);
  report.Paragraph("World " + spec.world.string() + " with " + spec.world_key + " set to each of " +
                   std::to_string(variants.size()) + " values, one generated dataset each. Recall is " +
                   metric + " (the fraction of all queries whose match lies within " +
                   ShortestDouble(spec.radius_m) + " m of the ground-truth reference frame); for " +
                   "sequence matchers the best cell over d, l and frame skip of each value; chance is a " +
                   "reference frame drawn at random, per variant (the route and the traverses may change "
                   "with the value).");
  // One line per method (per depth source for the sequence matchers), and chance: its title,
  // and the method and depth source its rows are matched by ("" = any).
  struct Line {
    std::string title, method, source;
  };
  std::vector<Line> lines;
  for (const std::string& m : spec.methods) {
    if (!IsSequenceMatcher(m)) {
      lines.push_back({MethodLabel(spec, m), MethodName(m), ""});
      continue;
    }
    for (const NamedDepthSource& src : spec.depth_sources)
      lines.push_back({MethodName(m) + " best cell" + (spec.depth_sources.size() > 1 ? " (" + src.name + ")" : ""),
                       MethodName(m), src.name});
  }
  lines.push_back({"chance (random reference frame)", "chance", ""});
  std::vector<std::vector<std::string>> table;  // value, query, line, recall, its interval, best cell
  const RowIndex index(rows);
  for (const TraverseCamera& q : spec.queries) {
    LinePlot plot;
    plot.title = metric + " vs " + spec.world_key + ": query " + q.traverse + "/" + q.camera;
    plot.xlabel = spec.world_key;
    plot.ylabel = metric;
    for (const Line& line : lines) {
      Series series;
      series.title = line.title;
      for (const WorldVariant& v : variants) {
        const std::string value = ShortestDouble(v.value);
        double best = std::nan("");
        std::string cell;
        Params best_params;
        for (const ResultRow& r : rows) {
          if (r.metric != metric || Get(r.params, spec.world_key) != value ||
              Get(r.params, "method") != line.method || Get(r.params, "query_traverse") != q.traverse ||
              Get(r.params, "query_camera") != q.camera ||
              (!line.source.empty() && Get(r.params, "depth_source") != line.source))
            continue;
          if (std::isnan(best) || r.value > best) {
            best = r.value;
            best_params = r.params;
            if (!line.source.empty())
              cell = "d=" + Get(r.params, "d") + " l=" + Get(r.params, "l") + " skip=" + Get(r.params, "skip");
          }
        }
        series.x.push_back(v.value);
        series.y.push_back(best);
        table.push_back({value, q.traverse + "/" + q.camera, line.title, Fixed(best),
                         IntervalNote(index, best_params, best), cell});
      }
      plot.series.push_back(series);
    }
    const std::string stem = Slug("recall_vs_" + spec.world_key + "_" + q.traverse + "_" + q.camera);
    PlotLines(plot, fig / stem);
    report.Section("Query " + q.traverse + "/" + q.camera);
    report.Figure(spec.output, "figures/" + stem, plot.title);
  }
  report.Section("Recall per value");
  report.Table({spec.world_key, "query", "method", metric,
                "95 % interval (Wilson, over the queries; a best cell's leaves out its choice)", "best cell"},
               table);
  report.Section("Each value's own report");
  std::vector<std::vector<std::string>> links;
  for (const WorldVariant& v : variants)
    links.push_back({ShortestDouble(v.value), (fs::path("worlds") / v.label / "index.html").string(),
                     (fs::path("worlds") / v.label / "world.yaml").string()});
  report.Table({spec.world_key, "report", "world"}, links);
  const fs::path html = spec.output / "index.html";
  report.Write(html);
  return html;
}

}  // namespace janus::experiments
