// The figures and report of a sweep (experiments/figures.h), directly, from hand-made result
// rows: which figures a sweep's axes give, that every recall figure and table carries the
// chance level, and that the tables hold the numbers of the rows (real gnuplot, real PNGs).
#include "experiments/figures.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/io.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

SweepSpec Spec(const fs::path& out) {
  SweepSpec s;
  s.name = "figs";
  s.dataset = out / "no-dataset";  // The report reads rows only.
  s.output = out;
  s.reference = {"ref", "rear"};
  s.queries = {{"q1", "front"}};
  s.methods = {"vlad_top1", "seq2single"};
  s.depth_sources = {{"gt", 0, "", {}}};
  s.depth_threshold_m = {10, 30, 50};
  s.seq_len = {1, 4, 12};
  s.frame_skip = {1};
  s.radius_m = 30;
  s.radii_m = {0, 10, 20, 30};
  return s;
}

ResultRow Row(std::map<std::string, std::string> params, double r, double value) {
  params["query_traverse"] = "q1";
  params["query_camera"] = "front";
  char m[32];
  std::snprintf(m, sizeof(m), "recall@%gm", r);
  return {params, m, value};
}

// vlad_top1: r / 100; chance: 0.01 + r / 1000; seq2single cell (d, l): d / 100 + l / 1000.
// Every method's row counts 201 queries (chance has no count: it is an expectation).
std::vector<ResultRow> Rows(const SweepSpec& s, bool with_chance) {
  std::vector<ResultRow> rows;
  auto queries = [](std::map<std::string, std::string> params) {
    ResultRow row = Row(std::move(params), 0, 201);
    row.metric = "queries";
    return row;
  };
  rows.push_back(queries({{"method", "vlad_top1"}}));
  for (double d : s.depth_threshold_m)
    for (int l : s.seq_len) {
      char ds[16];
      std::snprintf(ds, sizeof(ds), "%g", d);
      rows.push_back(queries({{"method", "seq2single"}, {"depth_source", "gt"}, {"d", ds},
                              {"l", std::to_string(l)}, {"skip", "1"}}));
    }
  for (double r : s.radii_m) {
    rows.push_back(Row({{"method", "vlad_top1"}}, r, r / 100));
    if (with_chance) rows.push_back(Row({{"method", "chance"}}, r, 0.01 + r / 1000));
    for (double d : s.depth_threshold_m)
      for (int l : s.seq_len) {
        char ds[16];
        std::snprintf(ds, sizeof(ds), "%g", d);
        rows.push_back(Row({{"method", "seq2single"}, {"depth_source", "gt"}, {"d", ds},
                            {"l", std::to_string(l)}, {"skip", "1"}},
                           r, d / 100 + l / 1000.0));
      }
  }
  return rows;
}

bool IsPng(const fs::path& p) {
  return fs::exists(p) && ReadFile(p).compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

TEST(SweepFigures, RecallCurvesAndGridsCarryTheChanceLevelAndTheRowsNumbers) {
  testing_util::TempDir tmp;
  const SweepSpec spec = Spec(tmp.path() / "out");
  const fs::path index = WriteSweepReport(spec, Rows(spec, true), {{"features", 1.5, 10}});
  ASSERT_EQ(index, spec.output / "index.html");
  const std::string html = ReadFile(index);
  const fs::path fig = spec.output / "figures";
  EXPECT_TRUE(IsPng(fig / "recall_radius_q1_front.png"));
  EXPECT_TRUE(IsPng(fig / "grid_q1_gt_skip1_heat.png"));
  EXPECT_TRUE(IsPng(fig / "grid_q1_gt_skip1_surface.png"));
  EXPECT_TRUE(fs::exists(spec.output / "sweep.resolved.yaml"));
  for (const auto& e : fs::directory_iterator(fig))  // No gnuplot script or data left behind.
    EXPECT_THAT(e.path().extension().string(), ::testing::AnyOf(".png", ".pdf", ".svg")) << e.path();

  // The recall-vs-radius table: every curve at 30 m, the chance curve among them, each
  // measured recall with its 95 % Wilson interval over its 201 queries (by hand: 0.3 of 201
  // gives [0.241, 0.367], 0.512 gives [0.443, 0.580]); chance, an expectation, has none.
  EXPECT_THAT(html, HasSubstr("<td>chance (random reference frame)</td><td>0.040</td><td>-</td>"));
  EXPECT_THAT(html, HasSubstr("<td>vlad_top1</td><td>0.300</td><td>[0.241, 0.367]</td>"));
  // The grid is larger than six cells: its best cell stands for seq2single.
  EXPECT_THAT(html, HasSubstr("<td>seq2single best (l=12, d=50, skip=1, gt)</td><td>0.512</td>"
                              "<td>[0.443, 0.580]</td>"));
  // The grid's title states the chance level, its table the best cell and its interval, the
  // corner, chance.
  EXPECT_THAT(html, HasSubstr("recall@30m: q1 vs ref, gt, skip 1x (chance 0.040)"));
  EXPECT_THAT(html, HasSubstr("<td>q1</td><td>gt</td><td>1x</td><td>50</td><td>12</td><td>0.512</td>"
                              "<td>[0.443, 0.580]</td><td>0.101</td><td>0.040</td>"));
}

TEST(SweepFigures, EverySequenceMatcherGetsItsOwnGrid) {
  // seq2single+layout (another registered sequence matcher) beside seq2single: its cells
  // 0.3 + seq2single's, so its best cell is the same (d = 50, l = 12) at 0.812.
  testing_util::TempDir tmp;
  SweepSpec spec = Spec(tmp.path() / "out");
  spec.methods.push_back("seq2single+layout");
  std::vector<ResultRow> rows = Rows(spec, true);
  for (const ResultRow& r : Rows(spec, false))
    if (r.params.at("method") == "seq2single") {
      ResultRow other = r;
      other.params["method"] = "seq2single+layout";
      if (other.metric != "queries") other.value += 0.3;  // The same 201 queries.
      rows.push_back(other);
    }
  const std::string html = ReadFile(WriteSweepReport(spec, rows, {}));
  const fs::path fig = spec.output / "figures";
  EXPECT_TRUE(IsPng(fig / "grid_q1_gt_skip1_heat.png"));  // seq2single's names as they were.
  EXPECT_TRUE(IsPng(fig / "grid_seq2single_layout_q1_gt_skip1_heat.png"));
  EXPECT_TRUE(IsPng(fig / "grid_seq2single_layout_q1_gt_skip1_surface.png"));
  EXPECT_THAT(html, HasSubstr("recall@30m: seq2single+layout, q1 vs ref, gt, skip 1x (chance 0.040)"));
  EXPECT_THAT(html, HasSubstr("<td>seq2single+layout, q1</td><td>gt</td><td>1x</td><td>50</td><td>12</td>"
                              "<td>0.812</td><td>[0.752, 0.860]</td><td>0.401</td><td>0.040</td>"));
  EXPECT_THAT(html, HasSubstr("<td>q1</td><td>gt</td><td>1x</td><td>50</td><td>12</td><td>0.512</td>"));
}

TEST(SweepFigures, NoChanceRowsNoChanceCurve) {
  testing_util::TempDir tmp;
  const SweepSpec spec = Spec(tmp.path() / "out");
  const std::string html = ReadFile(WriteSweepReport(spec, Rows(spec, false), {}));
  EXPECT_THAT(html, Not(HasSubstr("chance (random reference frame)")));
  EXPECT_THAT(html, Not(HasSubstr("(chance ")));
  EXPECT_THAT(html, HasSubstr("<td>vlad_top1</td><td>0.300</td>"));
}

}  // namespace
}  // namespace janus::experiments
