#include "experiments/results_db.h"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/format.h"
#include "core/io.h"

namespace fs = std::filesystem;

namespace janus::experiments {

std::string RecallMetric(double radius_m) { return "recall@" + ShortestDouble(radius_m) + "m"; }

double FindValue(const std::vector<ResultRow>& rows, const std::map<std::string, std::string>& match,
                 const std::string& metric) {
  for (const ResultRow& r : rows) {
    if (r.metric != metric) continue;
    bool ok = true;
    for (const auto& [k, v] : match) {
      const auto it = r.params.find(k);
      if ((it == r.params.end() ? std::string() : it->second) != v) {
        ok = false;
        break;
      }
    }
    if (ok) return r.value;
  }
  return std::nan("");
}

namespace {

bool ParseNumber(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return *end == '\0';
}

std::string NumText(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}


std::string QuoteIdent(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::vector<std::string> Columns(const std::vector<ResultRow>& rows) {
  std::set<std::string> names;
  for (const auto& r : rows)
    for (const auto& [k, v] : r.params) names.insert(k);
  return {names.begin(), names.end()};
}

class Db {
 public:
  explicit Db(const fs::path& p, int flags) {
    if (sqlite3_open_v2(p.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      JANUS_INPUT_ERROR(p.string() << ": cannot open SQLite database: " << msg);
    }
    path_ = p.string();
  }
  ~Db() { sqlite3_close(db_); }
  void Exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : "?";
      sqlite3_free(err);
      JANUS_FAILURE(path_ << ": SQLite: " << msg << " in: " << sql.substr(0, 200));
    }
  }
  sqlite3_stmt* Prepare(const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK)
      JANUS_FAILURE(path_ << ": SQLite: " << sqlite3_errmsg(db_));
    return st;
  }
  const char* Error() { return sqlite3_errmsg(db_); }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

}  // namespace

void SortRows(std::vector<ResultRow>* rows) {
  std::stable_sort(rows->begin(), rows->end(), [](const ResultRow& a, const ResultRow& b) {
    if (a.params != b.params) return a.params < b.params;
    return a.metric < b.metric;
  });
}

void WriteResultsDb(const fs::path& path, std::vector<ResultRow> rows,
                    const std::map<std::string, std::string>& meta) {
  SortRows(&rows);
  const std::vector<std::string> cols = Columns(rows);
  WriteAtomicWith(path, [&](const fs::path& tmp) {
    {
      Db db(tmp, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
      db.Exec("PRAGMA journal_mode=OFF; PRAGMA synchronous=OFF; PRAGMA page_size=4096;");
      std::string create = "CREATE TABLE results (";
      for (const auto& c : cols) create += QuoteIdent(c) + ", ";
      create += "metric TEXT NOT NULL, value REAL)";
      db.Exec(create);
      db.Exec("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)");
      db.Exec("BEGIN");
      std::string insert = "INSERT INTO results VALUES (";
      for (size_t i = 0; i < cols.size() + 2; ++i) insert += (i ? ",?" : "?");
      insert += ")";
      sqlite3_stmt* st = db.Prepare(insert);
      for (const auto& r : rows) {
        sqlite3_reset(st);
        for (size_t i = 0; i < cols.size(); ++i) {
          const auto it = r.params.find(cols[i]);
          const int idx = static_cast<int>(i) + 1;
          double v;
          if (it == r.params.end()) sqlite3_bind_null(st, idx);
          else if (ParseNumber(it->second, &v)) sqlite3_bind_double(st, idx, v);
          else sqlite3_bind_text(st, idx, it->second.c_str(), -1, SQLITE_TRANSIENT);
        }
        const int n = static_cast<int>(cols.size());
        sqlite3_bind_text(st, n + 1, r.metric.c_str(), -1, SQLITE_TRANSIENT);
        if (std::isnan(r.value)) sqlite3_bind_null(st, n + 2);
        else sqlite3_bind_double(st, n + 2, r.value);
        if (sqlite3_step(st) != SQLITE_DONE) {
          sqlite3_finalize(st);
          JANUS_FAILURE(tmp.string() << ": SQLite insert failed: " << db.Error());
        }
      }
      sqlite3_finalize(st);
      sqlite3_stmt* mt = db.Prepare("INSERT INTO meta VALUES (?, ?)");
      for (const auto& [k, v] : meta) {
        sqlite3_reset(mt);
        sqlite3_bind_text(mt, 1, k.c_str(), -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(mt, 2, v.c_str(), -1, SQLITE_TRANSIENT);
        sqlite3_step(mt);
      }
      sqlite3_finalize(mt);
      db.Exec("COMMIT");
    }
  });
}

std::vector<ResultRow> ReadResultsDb(const fs::path& path) {
  if (!fs::exists(path)) JANUS_INPUT_ERROR(path.string() << ": results database is missing");
  Db db(path, SQLITE_OPEN_READONLY);
  sqlite3_stmt* st = db.Prepare("SELECT * FROM results");
  std::vector<ResultRow> rows;
  const int n = sqlite3_column_count(st);
  while (sqlite3_step(st) == SQLITE_ROW) {
    ResultRow r;
    for (int i = 0; i < n; ++i) {
      const std::string name = sqlite3_column_name(st, i);
      const int type = sqlite3_column_type(st, i);
      if (name == "metric") {
        r.metric = reinterpret_cast<const char*>(sqlite3_column_text(st, i));
      } else if (name == "value") {
        r.value = type == SQLITE_NULL ? std::nan("") : sqlite3_column_double(st, i);
      } else if (type == SQLITE_FLOAT || type == SQLITE_INTEGER) {
        r.params[name] = ShortestDouble(sqlite3_column_double(st, i));
      } else if (type == SQLITE_TEXT) {
        r.params[name] = reinterpret_cast<const char*>(sqlite3_column_text(st, i));
      }
    }
    rows.push_back(std::move(r));
  }
  sqlite3_finalize(st);
  return rows;
}

void WriteResultsCsv(const fs::path& path, std::vector<ResultRow> rows) {
  SortRows(&rows);
  const std::vector<std::string> cols = Columns(rows);
  std::ostringstream s;
  for (const auto& c : cols) s << c << ",";
  s << "metric,value\n";
  for (const auto& r : rows) {
    for (const auto& c : cols) {
      const auto it = r.params.find(c);
      s << (it == r.params.end() ? "" : it->second) << ",";
    }
    s << r.metric << "," << NumText(r.value) << "\n";
  }
  WriteFileAtomic(path, s.str());
}

std::string RowsToText(std::vector<ResultRow> rows) {
  SortRows(&rows);
  std::ostringstream s;
  for (const auto& r : rows) {
    for (const auto& [k, v] : r.params) s << k << "=" << v << ";";
    s << r.metric << "=" << NumText(r.value) << "\n";
  }
  return s.str();
}

}  // namespace janus::experiments
