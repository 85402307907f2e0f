// Sweep results as data: one row per (cell, metric), every parameter a column.
// Stored in SQLite (results.sqlite) and exported as a tidy CSV (results.csv).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace janus::experiments {

// One measured value of one cell of a sweep.
struct ResultRow {
  std::map<std::string, std::string> params;  // Parameter name -> value (numbers as text).
  std::string metric;                          // e.g. "recall@30m", "recall@1", "auc".
  double value = 0;                            // NaN allowed (stored as NULL).
};

// The metric name of recall within `radius_m` metres ("recall@30m"): every writer and reader
// of result rows spells it through this.
std::string RecallMetric(double radius_m);

// Sorts rows canonically (by params, then metric) so results are independent of the order
// in which cells were computed (threads, shards, resumes).
void SortRows(std::vector<ResultRow>* rows);

// Writes rows (sorted canonically) to a fresh SQLite database at `path`, atomically
// (built at a temporary path, then renamed). Table `results`: one column per parameter
// name (union over rows, sorted; numeric-looking values stored as REAL), then metric TEXT,
// value REAL. Table `meta`: key/value pairs.
void WriteResultsDb(const std::filesystem::path& path, std::vector<ResultRow> rows,
                    const std::map<std::string, std::string>& meta = {});
// Reads every row back (params from every column except metric/value; NULL params skipped).
std::vector<ResultRow> ReadResultsDb(const std::filesystem::path& path);
// The tidy CSV: header = parameter columns, metric, value; rows sorted. Atomic.
void WriteResultsCsv(const std::filesystem::path& path, std::vector<ResultRow> rows);

// The value of `metric` in the first of `rows` whose params hold every key and value of
// `match` (other params free; a key a row lacks reads as ""); NaN when no row does.
double FindValue(const std::vector<ResultRow>& rows, const std::map<std::string, std::string>& match,
                 const std::string& metric);

// Canonical text of one row set (used to compare runs exactly).
std::string RowsToText(std::vector<ResultRow> rows);

}  // namespace janus::experiments
