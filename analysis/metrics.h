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
  double radius_m = 10;                          // Localisation radius for recall@N and PR.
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

struct Metrics {
  int num_queries = 0;
  int num_misses = 0;                            // Queries the matcher did not match.
  std::vector<std::pair<double, double>> recall_at_radius;  // (r metres, recall)
  std::vector<std::pair<int, double>> recall_at_n;          // (N, recall); N beyond the list is omitted
  std::vector<PrPoint> pr_curve;                 // One point per distinct score, ascending threshold.
  double pr_auc = 0;                             // Area under the PR curve (step integration).
  double recall_at(double r) const;              // Recall at radius r (from the sweep).
  std::string BriefReport() const;
};

// InputError if the matches do not cover exactly the ground truth's queries.
Metrics Evaluate(const std::vector<QueryMatch>& matches, const GroundTruth& gt,
                 const EvaluationOptions& options);

// matches.csv: query,match,score,candidates,retrieved (lists ';'-separated; score 'inf'
// for a miss). Written atomically.
void WriteMatchesCsv(const std::filesystem::path& path, const std::vector<QueryMatch>& matches);
std::vector<QueryMatch> ReadMatchesCsv(const std::filesystem::path& path);
// metrics.csv: metric,parameter,value rows; pr.csv: threshold,precision,recall. Atomic.
void WriteMetricsCsv(const std::filesystem::path& path, const Metrics& metrics);
void WritePrCsv(const std::filesystem::path& path, const Metrics& metrics);

}  // namespace janus
