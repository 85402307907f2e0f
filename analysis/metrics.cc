#include "analysis/metrics.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"
#include "core/io.h"

namespace fs = std::filesystem;

namespace janus {

void EvaluationOptions::Check() const {
  JANUS_CHECK_OPTION(EvaluationOptions, radius_m, radius_m >= 0);
  JANUS_CHECK_OPTION(EvaluationOptions, max_radius_m, max_radius_m >= 0);
  JANUS_CHECK_OPTION(EvaluationOptions, radius_step_m, radius_step_m > 0);
  for (int n : recall_at_n) JANUS_CHECK_OPTION(EvaluationOptions, n, n >= 1);
}

double Metrics::recall_at(double r) const {
  JANUS_CHECK_MSG(has_positions, "recall at a radius needs ground truth from positions");
  for (const auto& [radius, recall] : recall_at_radius)
    if (std::abs(radius - r) < 1e-9) return recall;
  JANUS_CHECK_MSG(false, "radius " << r << " not in the sweep");
  return 0;
}

std::string Metrics::BriefReport() const {
  std::ostringstream s;
  s << num_queries << " queries, " << num_misses << " misses\n";
  if (has_positions) {
    s << "matcher recall@1 within " << radius_m << " m: " << matcher_recall;
    for (double r : {10.0, 30.0})
      for (const auto& [radius, recall] : recall_at_radius)
        if (std::abs(radius - r) < 1e-9) s << "; within " << r << " m: " << recall;
  } else {
    s << "matcher recall@1 (a listed reference): " << matcher_recall;
  }
  if (num_queries > 0)
    s << " (95 % interval of the first " << WilsonIntervalText(matcher_recall, num_queries) << " over "
      << num_queries << " queries)";
  s << "\nretrieval";
  if (has_positions) s << " (within " << radius_m << " m)";
  if (retrieval_recall_at_n.empty()) s << ": no ranked lists in the matches";
  for (size_t i = 0; i < retrieval_recall_at_n.size(); ++i)
    s << (i ? "," : "") << " recall@" << retrieval_recall_at_n[i].first << " "
      << retrieval_recall_at_n[i].second;
  s << "\nPR AUC of the matcher's scores: " << pr_auc;
  return s.str();
}

RecallInterval WilsonInterval(double fraction, int n, double z) {
  JANUS_CHECK_MSG(n >= 0 && fraction >= 0 && fraction <= 1 && z > 0,
                  "WilsonInterval: fraction " << fraction << " of " << n << " queries, z " << z);
  if (n == 0) return {};
  const double z2n = z * z / n;
  const double centre = (fraction + z2n / 2) / (1 + z2n);
  const double half = z * std::sqrt(fraction * (1 - fraction) / n + z2n / (4.0 * n)) / (1 + z2n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::string WilsonIntervalText(double fraction, int n) {
  if (std::isnan(fraction) || n < 1) return "-";
  const RecallInterval ci = WilsonInterval(std::clamp(fraction, 0.0, 1.0), n);
  char buf[48];
  std::snprintf(buf, sizeof(buf), "[%.3f, %.3f]", ci.low, ci.high);
  return buf;
}

Metrics Evaluate(const std::vector<QueryMatch>& matches, const GroundTruth& gt,
                 const EvaluationOptions& options) {
  options.Check();
  const int nq = gt.num_queries();
  if (static_cast<int>(matches.size()) != nq)
    JANUS_INPUT_ERROR("evaluate: " << matches.size() << " matches for " << nq
                                   << " ground-truth queries (every query must have a row; "
                                      "misses are rows with match -1)");
  std::vector<const QueryMatch*> by_query(nq, nullptr);
  for (const auto& m : matches) {
    if (m.query < 0 || m.query >= nq || by_query[m.query])
      JANUS_INPUT_ERROR("evaluate: query " << m.query << " is duplicated or out of range [0, " << nq << ")");
    by_query[m.query] = &m;
  }
  Metrics out;
  out.num_queries = nq;
  out.has_positions = gt.has_positions();
  out.radius_m = out.has_positions ? options.radius_m : 0;
  for (const auto* m : by_query) out.num_misses += m->match < 0;
  auto recall = [&](double r) {
    int ok = 0;
    for (int q = 0; q < nq; ++q) ok += gt.IsCorrect(q, by_query[q]->match, r);
    return nq ? static_cast<double>(ok) / nq : 0.0;
  };
  out.matcher_recall = recall(options.radius_m);
  if (out.has_positions) {
    const int steps = static_cast<int>(std::floor(options.max_radius_m / options.radius_step_m + 1e-9));
    for (int i = 0; i <= steps; ++i) {
      const double r = i * options.radius_step_m;
      out.recall_at_radius.push_back({r, recall(r)});
    }
  }
  for (int n : options.recall_at_n) {
    // Needs the ranked retrieval list of every query (lists shorter than n hold the whole
    // reference).
    bool available = true;
    int ok = 0;
    for (int q = 0; q < nq; ++q) {
      const auto& list = by_query[q]->retrieved;
      if (list.empty()) available = false;
      for (int i = 0; i < std::min<int>(n, list.size()); ++i)
        if (gt.IsCorrect(q, list[i], options.radius_m)) {
          ++ok;
          break;
        }
    }
    if (available) out.retrieval_recall_at_n.push_back({n, nq ? static_cast<double>(ok) / nq : 0.0});
  }
  // PR over match scores: accept matches with score <= t; recall over all queries.
  std::vector<std::pair<double, bool>> scored;
  for (int q = 0; q < nq; ++q)
    if (by_query[q]->match >= 0 && std::isfinite(by_query[q]->score))
      scored.push_back({by_query[q]->score, gt.IsCorrect(q, by_query[q]->match, options.radius_m)});
  std::sort(scored.begin(), scored.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  int tp = 0;
  double prev_recall = 0;
  for (size_t i = 0; i < scored.size(); ++i) {
    tp += scored[i].second;
    if (i + 1 < scored.size() && scored[i + 1].first == scored[i].first) continue;
    PrPoint p;
    p.threshold = scored[i].first;
    p.precision = static_cast<double>(tp) / (i + 1);
    p.recall = nq ? static_cast<double>(tp) / nq : 0.0;
    out.pr_auc += (p.recall - prev_recall) * p.precision;
    prev_recall = p.recall;
    out.pr_curve.push_back(p);
  }
  return out;
}

namespace {

std::string Num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

std::string JoinList(const std::vector<int>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ";" : "") + std::to_string(v[i]);
  return s;
}

std::vector<int> SplitList(const std::string& s, const std::string& where) {
  std::vector<int> out;
  for (const std::string& tok : SplitFields(s, ';')) {
    if (tok.empty()) continue;
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(tok.c_str(), &end, 10);
    if (*end != '\0' || errno == ERANGE || v < INT_MIN || v > INT_MAX)
      JANUS_INPUT_ERROR(where << ": '" << tok << "' is not a frame index");
    out.push_back(static_cast<int>(v));
  }
  return out;
}

}  // namespace

void WriteMatchesCsv(const fs::path& path, const std::vector<QueryMatch>& matches) {
  std::ostringstream s;
  s << "query,match,score,candidates,retrieved\n";
  for (const auto& m : matches)
    s << m.query << ',' << m.match << ',' << Num(m.score) << ',' << JoinList(m.candidates) << ','
      << JoinList(m.retrieved) << '\n';
  WriteFileAtomic(path, s.str());
}

std::vector<QueryMatch> ReadMatchesCsv(const fs::path& path) {
  CsvReader csv(ReadFile(path));
  std::vector<QueryMatch> out;
  bool header_read = false;
  auto header_error = [&] {
    JANUS_INPUT_ERROR(path.string() << ":1: header must be 'query,match,score,candidates,retrieved'");
  };
  while (csv.Next()) {
    const std::string where = path.string() + ":" + std::to_string(csv.line_number());
    if (!header_read) {
      if (csv.line_number() != 1 || csv.line().rfind("query,match,score", 0) != 0) header_error();
      header_read = true;
      continue;
    }
    std::vector<std::string> f = csv.fields();
    while (f.size() < 5) f.push_back("");
    QueryMatch m;
    char* end = nullptr;
    errno = 0;
    const long q = std::strtol(f[0].c_str(), &end, 10);
    if (f[0].empty() || *end || errno == ERANGE || q < INT_MIN || q > INT_MAX)
      JANUS_INPUT_ERROR(where << ": bad query '" << f[0] << "'");
    m.query = static_cast<int>(q);
    const long mt = std::strtol(f[1].c_str(), &end, 10);
    if (f[1].empty() || *end || errno == ERANGE || mt < INT_MIN || mt > INT_MAX)
      JANUS_INPUT_ERROR(where << ": bad match '" << f[1] << "'");
    m.match = static_cast<int>(mt);
    m.score = f[2] == "inf" ? std::numeric_limits<double>::infinity() : std::strtod(f[2].c_str(), &end);
    if (f[2] != "inf" && (f[2].empty() || *end)) JANUS_INPUT_ERROR(where << ": bad score '" << f[2] << "'");
    m.candidates = SplitList(f[3], where);
    m.retrieved = SplitList(f[4], where);
    out.push_back(std::move(m));
  }
  if (!header_read && csv.line_number() > 0) header_error();  // Only empty lines.
  return out;
}

void WriteMetricsCsv(const fs::path& path, const Metrics& m) {
  std::ostringstream s;
  s << "metric,parameter,value\n";
  s << "num_queries,," << m.num_queries << "\n";
  s << "num_misses,," << m.num_misses << "\n";
  const std::string radius = m.has_positions ? Num(m.radius_m) : "";
  s << "matcher_recall_at_1," << radius << ',' << Num(m.matcher_recall) << '\n';
  for (const auto& [r, v] : m.recall_at_radius) s << "recall_at_radius_m," << Num(r) << ',' << Num(v) << '\n';
  for (const auto& [n, v] : m.retrieval_recall_at_n)
    s << "retrieval_recall_at_n," << n << ',' << Num(v) << '\n';
  s << "pr_auc,," << Num(m.pr_auc) << "\n";
  WriteFileAtomic(path, s.str());
}

void WritePrCsv(const fs::path& path, const Metrics& m) {
  std::ostringstream s;
  s << "threshold,precision,recall\n";
  for (const auto& p : m.pr_curve) s << Num(p.threshold) << ',' << Num(p.precision) << ',' << Num(p.recall) << '\n';
  WriteFileAtomic(path, s.str());
}

}  // namespace janus
