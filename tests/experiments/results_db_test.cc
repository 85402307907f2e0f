#include "experiments/results_db.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/io.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

using testing_util::TempDir;

std::vector<ResultRow> Rows() {
  return {
      {{{"method", "seq2single"}, {"d", "50"}, {"l", "12"}}, "recall@30m", 0.75},
      {{{"method", "netvlad"}}, "recall@30m", 0.25},
      {{{"method", "seq2single"}, {"d", "5"}, {"l", "1"}}, "recall@30m", std::nan("")},
      {{{"method", "seq2single"}, {"d", "5"}, {"l", "1"}}, "auc", 1.0 / 3.0},
  };
}

TEST(ResultsDb, RoundTripAndCanonicalOrder) {
  TempDir tmp;
  auto rows = Rows();
  WriteResultsDb(tmp.path() / "r.sqlite", rows, {{"sweep", "t"}});
  const auto back = ReadResultsDb(tmp.path() / "r.sqlite");
  ASSERT_EQ(back.size(), 4u);
  EXPECT_EQ(RowsToText(back), RowsToText(rows));
  // Order of insertion does not matter: reversed input gives the same file bytes.
  std::reverse(rows.begin(), rows.end());
  WriteResultsDb(tmp.path() / "r2.sqlite", rows, {{"sweep", "t"}});
  EXPECT_EQ(ReadFile(tmp.path() / "r.sqlite"), ReadFile(tmp.path() / "r2.sqlite"));
}

TEST(ResultsDb, EveryParameterIsAColumnInTheCsv) {
  TempDir tmp;
  WriteResultsCsv(tmp.path() / "r.csv", Rows());
  const std::string csv = ReadFile(tmp.path() / "r.csv");
  EXPECT_EQ(csv,
            "d,l,method,metric,value\n"
            "5,1,seq2single,auc,0.33333333333333331\n"
            "5,1,seq2single,recall@30m,nan\n"
            "50,12,seq2single,recall@30m,0.75\n"
            ",,netvlad,recall@30m,0.25\n");
}

}  // namespace
}  // namespace janus::experiments
