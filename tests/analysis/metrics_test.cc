// Recall, recall@N and PR/AUC against a hand-computed example; ground truth from positions
// and from CSV.
#include "analysis/metrics.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/io.h"
#include "tests/test_util.h"

namespace janus {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// References at x = 0, 10, 20, 30; queries at x = 1, 12, 29, 5, so the ground-truth frames
// are 0, 1, 3, 0. Matches: q0 -> 0 (exact, score .1), q1 -> 2 (10 m from its GT frame 1,
// score .2), q2 -> miss, q3 -> 3 (30 m from GT frame 0, score .3).
TEST(Metrics, HandComputedExample) {
  const GroundTruth gt = GroundTruthFromPositions({{0, 0}, {10, 0}, {20, 0}, {30, 0}},
                                                  {{1, 0}, {12, 0}, {29, 0}, {5, 0.5}});
  ASSERT_EQ(gt.correct, (std::vector<std::vector<int>>{{0}, {1}, {3}, {0}}));
  std::vector<QueryMatch> m(4);
  m[0] = {0, 0, 0.1, {0, 1}, {1, 0, 2, 3}};
  m[1] = {1, 2, 0.2, {2, 1}, {2, 3, 1, 0}};
  m[2] = {2, -1, kInf, {0, 1}, {0, 1, 2, 3}};
  m[3] = {3, 3, 0.3, {3, 2}, {3, 2, 1, 0}};
  EvaluationOptions o;
  o.radius_m = 10;
  o.recall_at_n = {1, 2, 5};
  const Metrics r = Evaluate(m, gt, o);
  EXPECT_EQ(r.num_queries, 4);
  EXPECT_EQ(r.num_misses, 1);
  ASSERT_EQ(r.recall_at_radius.size(), 61u);
  EXPECT_DOUBLE_EQ(r.recall_at(0), 0.25);
  EXPECT_DOUBLE_EQ(r.recall_at(9), 0.25);
  EXPECT_DOUBLE_EQ(r.recall_at(10), 0.5);
  EXPECT_DOUBLE_EQ(r.recall_at(29), 0.5);
  EXPECT_DOUBLE_EQ(r.recall_at(30), 0.75);  // the miss never counts
  EXPECT_DOUBLE_EQ(r.recall_at(60), 0.75);
  // recall@N at 10 m: q0 list {1,0,..}: frame 1 is 10 m from GT 0 -> correct at N=1;
  // q1 {2,..}: 10 m -> N=1; q2 {0,1,2,3}: GT 3, within 10 m: frames 2, 3 -> N=3;
  // q3 {3,2,1,0}: GT 0: frame 1 at rank 3 -> N=3.
  ASSERT_EQ(r.retrieval_recall_at_n.size(), 3u);
  EXPECT_DOUBLE_EQ(r.retrieval_recall_at_n[0].second, 0.5);
  EXPECT_DOUBLE_EQ(r.retrieval_recall_at_n[1].second, 0.5);
  EXPECT_DOUBLE_EQ(r.retrieval_recall_at_n[2].second, 1.0);
  EXPECT_TRUE(r.has_positions);
  EXPECT_DOUBLE_EQ(r.matcher_recall, 0.5);  // recall@1 of the matcher at the 10 m radius
  // PR at 10 m: scores .1 (ok), .2 (ok), .3 (wrong): (P, R) = (1, .25), (1, .5), (2/3, .5).
  ASSERT_EQ(r.pr_curve.size(), 3u);
  EXPECT_DOUBLE_EQ(r.pr_curve[2].precision, 2.0 / 3);
  EXPECT_DOUBLE_EQ(r.pr_curve[2].recall, 0.5);
  EXPECT_DOUBLE_EQ(r.pr_auc, 0.5);
  // The brief report gives the matcher's recall with its Wilson interval over the 4 queries
  // (by hand: 0.5 of 4 is [0.150, 0.850]).
  EXPECT_NE(r.BriefReport().find("(95 % interval of the first [0.150, 0.850] over 4 queries)"), std::string::npos)
      << r.BriefReport();
  // A missing query row is an input error, never silently dropped.
  m.pop_back();
  EXPECT_THROW(Evaluate(m, gt, o), InputError);
}

TEST(Metrics, CsvRoundTripAndGroundTruthCsv) {
  testing_util::TempDir tmp;
  std::vector<QueryMatch> m = {{0, 4, 0.25, {4, 5}, {4, 5, 6}}, {1, -1, kInf, {1}, {1}}};
  WriteMatchesCsv(tmp.path() / "matches.csv", m);
  const auto back = ReadMatchesCsv(tmp.path() / "matches.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].match, 4);
  EXPECT_DOUBLE_EQ(back[0].score, 0.25);
  EXPECT_EQ(back[0].retrieved, (std::vector<int>{4, 5, 6}));
  EXPECT_EQ(back[1].score, kInf);

  WriteFileAtomic(tmp.path() / "gt.csv", "query,ref\n0,4,5\n1,2\n");
  const GroundTruth gt = ReadGroundTruthCsv(tmp.path() / "gt.csv", 2, 7);
  EXPECT_FALSE(gt.has_positions());
  EXPECT_TRUE(gt.IsCorrect(0, 5, 0));
  EXPECT_FALSE(gt.IsCorrect(0, 6, 100));
  EXPECT_FALSE(gt.IsCorrect(1, -1, 100));
  const Metrics r = Evaluate(back, gt, EvaluationOptions());
  EXPECT_DOUBLE_EQ(r.matcher_recall, 0.5);
  // Frames that do not exist: one clear error naming file:line.
  WriteFileAtomic(tmp.path() / "bad.csv", "query,ref\n0,4\n1,9\n");
  try {
    ReadGroundTruthCsv(tmp.path() / "bad.csv", 2, 7);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
  }
  WriteFileAtomic(tmp.path() / "bad2.csv", "5,1\n");
  EXPECT_THROW(ReadGroundTruthCsv(tmp.path() / "bad2.csv", 2, 7), InputError);
}

// Without positions a radius means nothing: no recall-vs-radius, the matcher's recall@1 and
// the retrieval's recall@N named as such.
// Published values of the Wilson score interval at z = 1.96 (Newcombe 1998, table I, and
// Brown, Cai and DasGupta 2001): 50 of 100 gives [0.4038, 0.5962], 0 of 10 gives [0, 0.2775];
// all of 10 mirrors none of 10; no queries give [0, 1]; out-of-range input is refused.
TEST(Metrics, WilsonIntervalMatchesPublishedValues) {
  RecallInterval half = WilsonInterval(0.5, 100);
  EXPECT_NEAR(half.low, 0.4038, 5e-5);
  EXPECT_NEAR(half.high, 0.5962, 5e-5);
  RecallInterval none = WilsonInterval(0, 10);
  EXPECT_DOUBLE_EQ(none.low, 0);
  EXPECT_NEAR(none.high, 0.2775, 5e-5);
  RecallInterval all = WilsonInterval(1, 10);
  EXPECT_NEAR(all.low, 1 - none.high, 1e-12);
  EXPECT_DOUBLE_EQ(all.high, 1);
  // The paper world's night retrieval (67 of 201) and the 35 % it is measured against.
  RecallInterval night = WilsonInterval(67.0 / 201, 201);
  EXPECT_NEAR(night.low, 0.2718, 5e-5);
  EXPECT_NEAR(night.high, 0.4011, 5e-5);
  // A 90 % interval lies inside the 95 % one.
  RecallInterval ninety = WilsonInterval(67.0 / 201, 201, 1.645);
  EXPECT_GT(ninety.low, night.low);
  EXPECT_LT(ninety.high, night.high);
  RecallInterval empty = WilsonInterval(0, 0);
  EXPECT_DOUBLE_EQ(empty.low, 0);
  EXPECT_DOUBLE_EQ(empty.high, 1);
  EXPECT_DEATH(WilsonInterval(1.5, 10), "fraction 1.5 of 10 queries");
  EXPECT_DEATH(WilsonInterval(0.5, -1), "fraction 0.5 of -1 queries");
}

TEST(Metrics, CsvGroundTruthHasNoRadiusMetrics) {
  testing_util::TempDir tmp;
  WriteFileAtomic(tmp.path() / "gt.csv", "query,ref\n0,0\n1,1\n2,2\n3,3\n");
  const GroundTruth gt = ReadGroundTruthCsv(tmp.path() / "gt.csv", 4, 4);
  // Matcher: q0, q1 right, q2 wrong, q3 a miss. Retrieval: the right frame at rank 1, 2, 2, 4.
  const std::vector<QueryMatch> m = {{0, 0, 0.1, {0, 1}, {0, 1, 2, 3}},
                                     {1, 1, 0.2, {0, 1}, {0, 1, 2, 3}},
                                     {2, 1, 0.3, {1, 2}, {1, 2, 0, 3}},
                                     {3, -1, kInf, {0, 1}, {0, 1, 2, 3}}};
  EvaluationOptions o;
  o.recall_at_n = {1, 2, 4};
  const Metrics r = Evaluate(m, gt, o);
  EXPECT_FALSE(r.has_positions);
  EXPECT_TRUE(r.recall_at_radius.empty());
  EXPECT_DOUBLE_EQ(r.matcher_recall, 0.5);
  ASSERT_EQ(r.retrieval_recall_at_n.size(), 3u);
  EXPECT_DOUBLE_EQ(r.retrieval_recall_at_n[0].second, 0.25);  // differs from the matcher's 0.5
  EXPECT_DOUBLE_EQ(r.retrieval_recall_at_n[1].second, 0.75);
  EXPECT_DOUBLE_EQ(r.retrieval_recall_at_n[2].second, 1.0);
  WriteMetricsCsv(tmp.path() / "metrics.csv", r);
  const std::string csv = ReadFile(tmp.path() / "metrics.csv");
  EXPECT_EQ(csv.find("recall_at_radius_m"), std::string::npos) << csv;
  EXPECT_NE(csv.find("matcher_recall_at_1,,0.5\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("retrieval_recall_at_n,1,0.25\n"), std::string::npos) << csv;
  const std::string brief = r.BriefReport();
  EXPECT_NE(brief.find("matcher recall@1"), std::string::npos) << brief;
  EXPECT_NE(brief.find("retrieval recall@1 0.25"), std::string::npos) << brief;
  EXPECT_EQ(brief.find("m:"), std::string::npos) << brief;
}

// One rule for ground-truth fields: digits are 0-based indices, anything
// else a file name or stem; an ambiguous number is refused.
TEST(GroundTruthCsv, IndicesNamesAndStems) {
  testing_util::TempDir tmp;
  FrameNames q, ref;
  q.num_frames = ref.num_frames = 3;
  q.files = ref.files = {"0000000.jpg", "0000001.jpg", "0000002.jpg"};
  WriteFileAtomic(tmp.path() / "gt.csv", "0,0\n0000001.jpg,ref/0000001.jpg,2\n0000002,0000000\n");
  const GroundTruth gt = ReadGroundTruthCsv(tmp.path() / "gt.csv", q, ref);
  EXPECT_EQ(gt.correct, (std::vector<std::vector<int>>{{0}, {1, 2}, {0}}));
  // A header line, then names without numbers.
  FrameNames a;
  a.num_frames = 2;
  a.files = {"b.png", "a.png"};
  WriteFileAtomic(tmp.path() / "named.csv", "Query,Reference\nb.png,a\na,b.png\n");
  EXPECT_EQ(ReadGroundTruthCsv(tmp.path() / "named.csv", a, a).correct,
            (std::vector<std::vector<int>>{{1}, {0}}));
  // Files 1.png..3.png: "1" is frame index 1 = 2.png, but 1.png is frame 0: refused.
  FrameNames one;
  one.num_frames = 3;
  one.files = {"1.png", "2.png", "3.png"};
  WriteFileAtomic(tmp.path() / "amb.csv", "0,1.png\n1,2.png\n");
  try {
    ReadGroundTruthCsv(tmp.path() / "amb.csv", one, one);
    FAIL() << "an ambiguous number was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("amb.csv:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ambiguous"), std::string::npos) << e.what();
  }
  // An unknown name names the file and line.
  WriteFileAtomic(tmp.path() / "unknown.csv", "0,0\n1,0000007.jpg\n");
  try {
    ReadGroundTruthCsv(tmp.path() / "unknown.csv", q, ref);
    FAIL() << "an unknown name was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown.csv:2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace janus
