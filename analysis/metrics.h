// Place-recognition metrics over matcher decisions. Misses (match = -1) always count as
// failures and are never dropped (hloc evaluate).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "analysis/ground_truth.h"

namespace janus {

// One query's decision as analysis sees it (a row of matches.csv).
struct QueryMatch {
  int query = 0;
  int match = -1;                 // -1 = miss.
  double score = 0;               // Lower is better; +inf for a miss.
  std::vector<int> candidates;    // Top-N candidates given to the matcher.
  std::vector<int> retrieved;     // Ranked retrieval list (for recall@N), best first.
};

struct EvaluationOptions {
  double radius_m = 10;                          // Localisation radius (positions only) for recall@1, recall@N and PR.
  double max_radius_m = 60;                      // Recall-vs-radius swept 0..max in steps.
  double radius_step_m = 1;                      // Step of the sweep.
  std::vector<int> recall_at_n = {1, 5, 10, 20}; // N values of recall@N.
  void Check() const;
};

struct PrPoint {
  double threshold = 0;  // Accept matches with score <= threshold.
  double precision = 1;
  double recall = 0;
};

// What is measured, named for what it is. The matcher's decision is one reference frame per
// query: `matcher_recall` is its recall@1. The retrieval ranks every reference:
// `retrieval_recall_at_n` is the retrieval's recall@N (the same for every matcher over one
// retrieval). Radii exist only with positions: without them (CSV ground truth) a decision is
// correct when it is one of the listed references and `recall_at_radius` is empty.
struct Metrics {
  int num_queries = 0;
  int num_misses = 0;                            // Queries the matcher did not match.
  bool has_positions = false;                    // Ground truth from positions (radius metrics exist).
  double radius_m = 0;                           // Radius of matcher_recall, retrieval recall@N and PR (positions only).
  double matcher_recall = 0;                     // Matcher recall@1: correct decisions / queries (misses count as wrong).
  std::vector<std::pair<double, double>> recall_at_radius;  // (r metres, matcher recall); positions only.
  std::vector<std::pair<int, double>> retrieval_recall_at_n;  // (N, retrieval recall@N); N beyond the list is omitted.
  std::vector<PrPoint> pr_curve;                 // One point per distinct score, ascending threshold.
  double pr_auc = 0;                             // Area under the PR curve (step integration).
  double recall_at(double r) const;              // Matcher recall at radius r (from the sweep; positions only).
  std::string BriefReport() const;
};

// How far a recall measured on n queries can be trusted: the Wilson score interval of a
// binomial proportion (Wilson 1927; Brown, Cai and DasGupta 2001 recommend it over the normal
// approximation for small n and proportions near 0 or 1). `fraction` is the recall (the
// fraction of the n queries that succeed), z the normal quantile (1.96: a 95 % interval). It
// treats the queries as independent trials, which neighbouring frames of one traverse are
// not quite, so it is a lower bound on the uncertainty; and the best of many cells is biased
// upwards by the choice, which no interval of the one cell includes. n = 0 gives [0, 1].
struct RecallInterval {
  double low = 0;
  double high = 1;
};
RecallInterval WilsonInterval(double fraction, int n, double z = 1.96);
// "[0.272, 0.401]": the 95 % interval of `fraction` (clamped to [0, 1]) over n queries, three
// decimals; "-" when fraction is NaN or n < 1.
std::string WilsonIntervalText(double fraction, int n);

// InputError if the matches do not cover exactly the ground truth's queries.
Metrics Evaluate(const std::vector<QueryMatch>& matches, const GroundTruth& gt,
                 const EvaluationOptions& options);

// matches.csv: query,match,score,candidates,retrieved (lists ';'-separated; score 'inf'
// for a miss). Written atomically.
void WriteMatchesCsv(const std::filesystem::path& path, const std::vector<QueryMatch>& matches);
std::vector<QueryMatch> ReadMatchesCsv(const std::filesystem::path& path);
// metrics.csv: metric,parameter,value rows: num_queries, num_misses, matcher_recall_at_1
// (parameter: the radius in metres with positions, empty without), recall_at_radius_m (one
// row per radius; positions only), retrieval_recall_at_n (parameter N; the radius as above),
// pr_auc. pr.csv: threshold,precision,recall. Atomic.
void WriteMetricsCsv(const std::filesystem::path& path, const Metrics& metrics);
void WritePrCsv(const std::filesystem::path& path, const Metrics& metrics);

}  // namespace janus
