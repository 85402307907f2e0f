// seq2single on hand-built inputs whose answers are known by construction.
#include "matcher/seq2single.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/options.h"
#include "core/rng.h"
#include "matcher/keypoints.h"

namespace janus {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Distances of one query against frames 0..n-1 with dist[f][k] = (k == f) ? 0 : 1, so the
// per-channel minimum of channel k is 0 exactly when frame k is in the sequence.
QueryDistances IdentityDistances(int n, std::vector<int> candidates) {
  QueryDistances qd;
  qd.channels = n;
  qd.candidates = std::move(candidates);
  for (int f = 0; f < n; ++f) {
    qd.frames.push_back(f);
    for (int k = 0; k < n; ++k) qd.dist.push_back(k == f ? 0.f : 1.f);
  }
  return qd;
}

TEST(Seq2Single, SequenceOffsets) {
  EXPECT_EQ(SequenceOffsets(1, 1), (std::vector<int>{0}));
  EXPECT_EQ(SequenceOffsets(4, 1), (std::vector<int>{-2, -1, 0, 1}));
  EXPECT_EQ(SequenceOffsets(5, 1), (std::vector<int>{-2, -1, 0, 1, 2}));
  EXPECT_EQ(SequenceOffsets(3, 2), (std::vector<int>{-2, 0, 2}));
  EXPECT_EQ(SequenceOffsets(4, 4), (std::vector<int>{-8, -4, 0, 4}));
  // start: the candidate and the frames after it; end: the frames before it.
  EXPECT_EQ(SequenceOffsets(1, 3, SequenceAnchor::kStart), (std::vector<int>{0}));
  EXPECT_EQ(SequenceOffsets(4, 1, SequenceAnchor::kStart), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(SequenceOffsets(3, 2, SequenceAnchor::kStart), (std::vector<int>{0, 2, 4}));
  EXPECT_EQ(SequenceOffsets(1, 3, SequenceAnchor::kEnd), (std::vector<int>{0}));
  EXPECT_EQ(SequenceOffsets(4, 1, SequenceAnchor::kEnd), (std::vector<int>{-3, -2, -1, 0}));
  EXPECT_EQ(SequenceOffsets(3, 4, SequenceAnchor::kEnd), (std::vector<int>{-8, -4, 0}));
  // The offset each length adds is the one the shorter window lacks, for every anchor.
  for (SequenceAnchor a : {SequenceAnchor::kCentre, SequenceAnchor::kStart, SequenceAnchor::kEnd})
    for (int s : {1, 3})
      for (int l = 1; l <= 9; ++l) {
        std::vector<int> grown = l == 1 ? std::vector<int>{} : SequenceOffsets(l - 1, s, a);
        grown.push_back(SequenceOffsetAdded(l, s, a));
        std::sort(grown.begin(), grown.end());
        EXPECT_EQ(grown, SequenceOffsets(l, s, a)) << SequenceAnchorName(a) << " l=" << l << " s=" << s;
      }
}

TEST(Seq2Single, DepthFilterExcludesExactlyAtOrBeyondThreshold) {
  QueryDistances qd;
  qd.channels = 4;
  qd.candidates = {0};
  qd.frames = {0};
  qd.dist = {0.1f, 0.2f, 0.3f, 0.4f};
  // depths: just below d, exactly d, no return, beyond d.
  const KeypointDepthTable depth = {9.999f, 10.f, 0.f, 25.f};
  EXPECT_NEAR(ScoreCandidate(qd, 0, depth, 1, 10.0, 1, 1), 0.1, 1e-7);
  EXPECT_NEAR(ScoreCandidate(qd, 0, depth, 1, 10.001, 1, 1), (0.1 + 0.2) / 2, 1e-7);
  EXPECT_NEAR(ScoreCandidate(qd, 0, depth, 1, 25.001, 1, 1), (0.1 + 0.2 + 0.4) / 3, 1e-7);
  // No depth table: no filter at all (keypoints at depth 0 included).
  EXPECT_NEAR(ScoreCandidate(qd, 0, {}, 1, 10.0, 1, 1), 0.25, 1e-7);
}

TEST(Seq2Single, SequenceClippedAtBothEnds) {
  const int n = 5;
  const QueryDistances qd = IdentityDistances(n, {0, 4, 2});
  // l = 4 around 0: frames {-2,-1,0,1} -> {0, 1}: channels 0,1 at 0, others 1.
  EXPECT_NEAR(ScoreCandidate(qd, 0, {}, n, kInf, 4, 1), 3.0 / 5, 1e-7);
  // l = 4 around 4: frames {2,3,4,5} -> {2,3,4}.
  EXPECT_NEAR(ScoreCandidate(qd, 4, {}, n, kInf, 4, 1), 2.0 / 5, 1e-7);
  // l = 12 around 2 covers the whole traverse.
  EXPECT_NEAR(ScoreCandidate(qd, 2, {}, n, kInf, 12, 1), 0.0, 1e-7);
  // l = 1: the single frame.
  EXPECT_NEAR(ScoreCandidate(qd, 2, {}, n, kInf, 1, 1), 4.0 / 5, 1e-7);
  // start at 2, l = 4: frames {2, 3, 4, 5} -> {2, 3, 4}; end at 2: {-1, 0, 1, 2} -> {0, 1, 2}.
  EXPECT_NEAR(ScoreCandidate(qd, 2, {}, n, kInf, 4, 1, SequenceAnchor::kStart), 2.0 / 5, 1e-7);
  EXPECT_NEAR(ScoreCandidate(qd, 2, {}, n, kInf, 4, 1, SequenceAnchor::kEnd), 2.0 / 5, 1e-7);
  // start at 0, l = 2: {0, 1}; end at 4, l = 3: {2, 3, 4}.
  EXPECT_NEAR(ScoreCandidate(qd, 0, {}, n, kInf, 2, 1, SequenceAnchor::kStart), 3.0 / 5, 1e-7);
  EXPECT_NEAR(ScoreCandidate(qd, 4, {}, n, kInf, 3, 1, SequenceAnchor::kEnd), 2.0 / 5, 1e-7);
  // start at 4 sees only frame 4, as does end at 0 only frame 0.
  EXPECT_NEAR(ScoreCandidate(qd, 4, {}, n, kInf, 4, 1, SequenceAnchor::kStart), 4.0 / 5, 1e-7);
  EXPECT_NEAR(ScoreCandidate(qd, 0, {}, n, kInf, 4, 1, SequenceAnchor::kEnd), 4.0 / 5, 1e-7);
}

// The anchor decides which candidate wins. The query at frame 2 sees the places of the frames
// after it: channel k matches only in frame 3 + k (k = 0, 1, 2). Candidates 4 (what a
// retrieval that likes the most overlap returns first) and 2, l = 4:
//   centre: around 4 {2..5} holds 3, 4, 5 (score 0); around 2 {0..3} holds 3 (2/3) -> 4;
//   start:  from 4 {4..7} holds 4, 5 (1/3); from 2 {2..5} holds 3, 4, 5 (0) -> 2;
//   end:    to 4 {1..4} holds 3, 4 (1/3); to 2 {-1..2} none (1) -> 4.
TEST(Seq2Single, AnchorDecidesWhichCandidatesSequenceSeesTheQuery) {
  const int n = 12, C = 3;
  QueryDistances qd;
  qd.channels = C;
  qd.candidates = {4, 2};
  for (int f = 0; f < n; ++f) {
    qd.frames.push_back(f);
    for (int k = 0; k < C; ++k) qd.dist.push_back(f == k + 3 ? 0.f : 1.f);
  }
  const auto decide = [&](SequenceAnchor a) {
    std::vector<double> s;
    for (int c : qd.candidates) s.push_back(ScoreCandidate(qd, c, {}, n, kInf, 4, 1, a));
    return Decide(0, qd.candidates, s);
  };
  const MatchResult centre = decide(SequenceAnchor::kCentre), start = decide(SequenceAnchor::kStart),
                    end = decide(SequenceAnchor::kEnd);
  EXPECT_EQ(centre.match, 4);
  EXPECT_NEAR(centre.scores[0], 0, 1e-7);
  EXPECT_NEAR(centre.scores[1], 2.0 / 3, 1e-7);
  EXPECT_EQ(start.match, 2);
  EXPECT_NEAR(start.scores[0], 1.0 / 3, 1e-7);
  EXPECT_NEAR(start.scores[1], 0, 1e-7);
  EXPECT_EQ(end.match, 4);
  EXPECT_NEAR(end.scores[0], 1.0 / 3, 1e-7);
  EXPECT_NEAR(end.scores[1], 1, 1e-7);
}

TEST(Seq2Single, FrameSkipSpacesTheSequence) {
  const int n = 10;
  const QueryDistances qd = IdentityDistances(n, {5});
  // l = 3, s = 2 around 5: frames 3, 5, 7.
  EXPECT_NEAR(ScoreCandidate(qd, 5, {}, n, kInf, 3, 2), 7.0 / 10, 1e-7);
  // l = 4, s = 2 around 5: frames 1, 3, 5, 7.
  EXPECT_NEAR(ScoreCandidate(qd, 5, {}, n, kInf, 4, 2), 6.0 / 10, 1e-7);
  // l = 4, s = 4 around 5: frames -3 (clipped), 1, 5, 9.
  EXPECT_NEAR(ScoreCandidate(qd, 5, {}, n, kInf, 4, 4), 7.0 / 10, 1e-7);
  // Only channels of the sequence frames hit: with depth keeping only channel 3 of frame 3...
  KeypointDepthTable depth(n * n, 0.f);
  depth[3 * n + 3] = 5.f;  // frame 3, channel 3
  depth[4 * n + 4] = 5.f;  // frame 4 (not in the sequence), channel 4
  EXPECT_NEAR(ScoreCandidate(qd, 5, depth, n, 10.0, 3, 2), 0.0, 1e-7);
  depth[3 * n + 3] = 0.f;
  EXPECT_EQ(ScoreCandidate(qd, 5, depth, n, 10.0, 3, 2), kInf);
}

TEST(Seq2Single, AllFilteredCandidatesAreAMiss) {
  const int n = 4;
  const QueryDistances qd = IdentityDistances(n, {1, 2});
  const KeypointDepthTable depth(n * n, 50.f);  // everything beyond d = 20
  const double s1 = ScoreCandidate(qd, 1, depth, n, 20.0, 3, 1);
  const double s2 = ScoreCandidate(qd, 2, depth, n, 20.0, 3, 1);
  EXPECT_EQ(s1, kInf);
  EXPECT_EQ(s2, kInf);
  const MatchResult m = Decide(0, {1, 2}, {s1, s2});
  EXPECT_EQ(m.match, -1);
  EXPECT_EQ(m.score, kInf);
  // One finite candidate wins even if ranked later; ties go to the earlier rank.
  EXPECT_EQ(Decide(0, {1, 2}, {kInf, 0.5}).match, 2);
  EXPECT_EQ(Decide(0, {1, 2}, {0.5, 0.5}).match, 1);
}

// A traverse of random positive tensors (seeded), keypoints computed.
MatchTraverse RandomTraverse(int frames, int rows, int cols, int C, uint64_t seed,
                             std::vector<DenseTensor>* storage) {
  Rng rng(seed);
  MatchTraverse t;
  t.name = "fixture" + std::to_string(seed);
  storage->clear();
  for (int f = 0; f < frames; ++f) {
    DenseTensor x(rows, cols, C);
    for (auto& v : x.data) v = static_cast<float>(rng.Uniform(0.0, 1.0));
    storage->push_back(std::move(x));
  }
  for (auto& x : *storage) t.tensors.push_back(x.View());
  ComputeAllKeypoints(&t, 1);
  return t;
}

TEST(Seq2Single, MatcherFindsTheCopiedFrameAndIsThreadInvariant) {
  std::vector<DenseTensor> ref_store, q_store;
  MatchTraverse ref = RandomTraverse(20, 3, 4, 16, 11, &ref_store);
  // Queries are copies of reference frames 7 and 12.
  q_store = {ref_store[7], ref_store[12]};
  MatchTraverse query;
  query.name = "query";
  for (auto& x : q_store) query.tensors.push_back(x.View());
  ComputeAllKeypoints(&query, 1);
  Retrieval retrieval;
  retrieval.top_n = 3;
  retrieval.candidates = {{3, 7, 15}, {12, 0, 19}};
  retrieval.distances = {{0, 0, 0}, {0, 0, 0}};
  Seq2SingleOptions o;
  o.depth_threshold_m = kInf;
  o.seq_len = 1;
  Seq2SingleMatcher m(o);
  MatchContext ctx{&ref, &query, &retrieval};
  auto r1 = MatchAll(m, ctx, 1);
  EXPECT_EQ(r1[0].match, 7);
  EXPECT_NEAR(r1[0].score, 0.0, 1e-6);
  EXPECT_EQ(r1[1].match, 12);
  // Sequences and depth with many threads: identical to one thread, bit for bit.
  Rng rng(5);
  ref.keypoint_depth_m.assign(20, std::vector<float>(16));
  for (auto& d : ref.keypoint_depth_m)
    for (auto& v : d) v = static_cast<float>(rng.Uniform(0, 40));
  o.seq_len = 5;
  o.depth_threshold_m = 20;
  Seq2SingleMatcher m5(o);
  auto a = MatchAll(m5, ctx, 1);
  auto b = MatchAll(m5, ctx, 3);
  for (size_t q = 0; q < a.size(); ++q) {
    EXPECT_EQ(a[q].match, b[q].match);
    EXPECT_EQ(a[q].scores, b[q].scores);
  }
}

TEST(Seq2Single, GridEqualsCellByCellEvaluation) {
  std::vector<DenseTensor> ref_store, q_store;
  MatchTraverse ref = RandomTraverse(30, 2, 3, 8, 21, &ref_store);
  MatchTraverse query = RandomTraverse(6, 2, 3, 8, 22, &q_store);
  Rng rng(3);
  ref.keypoint_depth_m.assign(30, std::vector<float>(8));
  for (auto& d : ref.keypoint_depth_m)
    for (auto& v : d) v = rng.Bernoulli(0.1) ? 0.f : static_cast<float>(rng.Uniform(0, 50));
  const KeypointDepthTable depth = FlattenDepths(ref);
  GridSpec grid;
  grid.depth_thresholds_m = {5, 15, 30, 60};
  grid.seq_lens = {1, 2, 3, 6, 12};
  grid.frame_skips = {1, 2, 4};
  WindowSpec w;
  w.max_seq_len = 12;
  w.frame_skips = grid.frame_skips;
  std::vector<QueryDistances> dists;
  for (int q = 0; q < 6; ++q) {
    std::vector<int> cand = {rng.UniformInt(0, 29), rng.UniformInt(0, 29), 0, 29};
    dists.push_back(ComputeDistances(ref, query, q, cand, w));
  }
  const GridResult g = EvaluateGrid(dists, depth, 30, grid, 2);
  for (size_t id = 0; id < 4; ++id)
    for (size_t il = 0; il < 5; ++il)
      for (size_t is = 0; is < 3; ++is)
        for (int q = 0; q < 6; ++q) {
          const auto& cell = g.At(id, il, is)[q];
          for (size_t n = 0; n < dists[q].candidates.size(); ++n) {
            const double s = ScoreCandidate(dists[q], dists[q].candidates[n], depth, 30,
                                            grid.depth_thresholds_m[id],
                                            grid.seq_lens[il], grid.frame_skips[is]);
            EXPECT_EQ(cell.scores[n], s);
          }
        }
  // The same for the windows that start or end at the candidate (their own distances).
  for (SequenceAnchor a : {SequenceAnchor::kStart, SequenceAnchor::kEnd}) {
    SCOPED_TRACE(SequenceAnchorName(a));
    WindowSpec wa = w;
    wa.anchor = a;
    GridSpec ga = grid;
    ga.anchor = a;
    std::vector<QueryDistances> da;
    for (int q = 0; q < 6; ++q) da.push_back(ComputeDistances(ref, query, q, dists[q].candidates, wa));
    const GridResult r = EvaluateGrid(da, depth, 30, ga, 2);
    int differs = 0;
    for (size_t id = 0; id < 4; ++id)
      for (size_t il = 0; il < 5; ++il)
        for (size_t is = 0; is < 3; ++is)
          for (int q = 0; q < 6; ++q)
            for (size_t n = 0; n < da[q].candidates.size(); ++n) {
              const double s = ScoreCandidate(da[q], da[q].candidates[n], depth, 30, ga.depth_thresholds_m[id],
                                              ga.seq_lens[il], ga.frame_skips[is], a);
              EXPECT_EQ(r.At(id, il, is)[q].scores[n], s);
              differs += s != g.At(id, il, is)[q].scores[n];
            }
    EXPECT_GT(differs, 0);  // Another window, other scores.
  }
}

// The global term on a hand-built case: frames 0-3, identity distances (channel k is 0 only
// at frame k), the query's descriptor at cosine 1, 0.5, 0, 0.5 to the four frames. With g = 2
// the offsets are 2 (1 - cos) = 0, 1, 2, 1 and, windows of two from the candidate:
//   candidate 0 (frames 0, 1): channels min(0, 2), min(1, 1), min(1, 2), min(1, 2) = 0, 1, 1, 1: 0.75;
//   candidate 2 (frames 2, 3): min(3, 2), min(3, 2), min(2, 2), min(3, 1) = 2, 2, 2, 1: 1.75;
// without it both score 0.5 (two channels of four at 0).
TEST(Seq2Single, GlobalTermAddsGTimesTheDescriptorDistanceToEveryKeypointOfTheFrame) {
  QueryDistances qd = IdentityDistances(4, {2, 0});
  GlobalDescriptors ref, query;
  ref.source = "ref.npz";
  query.source = "query.npz";
  ref.rows.resize(4, 2);
  ref.rows << 1, 0, 0.5f, std::sqrt(0.75f), 0, 1, 0.5f, -std::sqrt(0.75f);
  query.rows.resize(1, 2);
  query.rows << 1, 0;
  const KeypointDepthTable no_depth;
  SetGlobalTerm(ref, query, 2, &qd);
  ASSERT_EQ(qd.frame_offset.size(), 4u);
  EXPECT_EQ(qd.frame_offset, (std::vector<float>{0, 1, 2, 1}));
  const auto S = SequenceAnchor::kStart;
  EXPECT_DOUBLE_EQ(ScoreCandidate(qd, 0, no_depth, 4, kInf, 2, 1, S), 0.75);
  EXPECT_DOUBLE_EQ(ScoreCandidate(qd, 2, no_depth, 4, kInf, 2, 1, S), 1.75);
  // l = 1: one frame, its offset added to all four channels: (3 + 4 * 2) / 4 for candidate 2.
  EXPECT_DOUBLE_EQ(ScoreCandidate(qd, 2, no_depth, 4, kInf, 1, 1, S), 2.75);
  // The grid adds the same offsets, and decides for candidate 0 (it ranked second).
  GridSpec grid{{kInf}, {1, 2}, {1}, S};
  const GridResult r = EvaluateGrid({qd}, no_depth, 4, grid, 2);
  EXPECT_EQ(r.At(0, 1, 0)[0].match, 0);
  EXPECT_EQ(r.At(0, 1, 0)[0].scores, (std::vector<double>{1.75, 0.75}));
  EXPECT_EQ(r.At(0, 0, 0)[0].scores, (std::vector<double>{2.75, 0.75}));
  // g = 0 removes the term: the paper's score, both 0.5.
  SetGlobalTerm(ref, query, 0, &qd);
  EXPECT_TRUE(qd.frame_offset.empty());
  EXPECT_DOUBLE_EQ(ScoreCandidate(qd, 2, no_depth, 4, kInf, 2, 1, S), 0.5);
  EXPECT_DOUBLE_EQ(ScoreCandidate(qd, 0, no_depth, 4, kInf, 2, 1, S), 0.5);
  // Descriptors that do not fit, and weights out of range, are input errors naming what.
  GlobalDescriptors wide = query;
  wide.rows.resize(1, 3);
  wide.rows << 1, 0, 0;
  auto message = [&](const GlobalDescriptors& r, const GlobalDescriptors& q, double g) {
    try {
      SetGlobalTerm(r, q, g, &qd);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(message(ref, wide, 2), ::testing::HasSubstr("ref.npz) have 2 dimensions, the query's (query.npz) 3"));
  GlobalDescriptors short_ref = ref;
  short_ref.rows.conservativeResize(3, 2);
  EXPECT_THAT(message(short_ref, query, 2), ::testing::HasSubstr("reference frame 3 has no descriptor in ref.npz"));
  EXPECT_THAT(message(ref, query, -1), ::testing::HasSubstr("global_weight"));
  EXPECT_THAT(message(ref, query, std::nan("")), ::testing::HasSubstr("global_weight"));
  EXPECT_THAT(message(ref, query, 1e4), ::testing::HasSubstr("global_weight"));
}

// The matcher form (janus match) scores as the sweep form does, the same for 1 and 3 threads,
// and refuses a global weight when the run has no descriptors.
TEST(Seq2Single, MatcherGlobalTermEqualsTheSweepFormAndNeedsDescriptors) {
  std::vector<DenseTensor> ref_store, q_store;
  MatchTraverse ref = RandomTraverse(20, 3, 4, 16, 11, &ref_store);
  MatchTraverse query = RandomTraverse(3, 3, 4, 16, 12, &q_store);
  Rng rng(8);
  GlobalDescriptors gr, gq;
  gr.rows.resize(20, 5);
  gq.rows.resize(3, 5);
  for (auto* g : {&gr, &gq}) {
    for (Eigen::Index i = 0; i < g->rows.size(); ++i) g->rows.data()[i] = static_cast<float>(rng.Uniform(-1, 1));
    g->rows.rowwise().normalize();
  }
  Retrieval retrieval;
  retrieval.top_n = 3;
  retrieval.candidates = {{3, 7, 15}, {12, 0, 19}, {5, 6, 17}};
  retrieval.distances = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  Seq2SingleOptions o;
  o.depth_threshold_m = kInf;
  o.seq_len = 4;
  o.sequence_anchor = SequenceAnchor::kStart;
  o.global_weight = 2;
  Seq2SingleMatcher m(o);
  MatchContext without{&ref, &query, &retrieval};
  EXPECT_THROW(MatchAll(m, without, 1), InputError);
  MatchContext ctx{&ref, &query, &retrieval, &gr, &gq};
  const auto a = MatchAll(m, ctx, 1), b = MatchAll(m, ctx, 3);
  const WindowSpec w{4, {1}, SequenceAnchor::kStart};
  int moved = 0;
  for (int q = 0; q < 3; ++q) {
    EXPECT_EQ(a[q].scores, b[q].scores);
    QueryDistances qd = ComputeDistances(ref, query, q, retrieval.candidates[q], w);
    const QueryDistances plain = qd;
    SetGlobalTerm(gr, gq, 2, &qd);
    for (size_t n = 0; n < 3; ++n) {
      const int r = retrieval.candidates[q][n];
      EXPECT_EQ(a[q].scores[n], ScoreCandidate(qd, r, {}, 20, kInf, 4, 1, SequenceAnchor::kStart));
      moved += a[q].scores[n] != ScoreCandidate(plain, r, {}, 20, kInf, 4, 1, SequenceAnchor::kStart);
    }
  }
  EXPECT_EQ(moved, 9);  // Every score has its term.
  EXPECT_EQ(o.ConfigString(), "seq2single;d=inf;l=4;s=1;anchor=start;g=2");
}

TEST(Seq2Single, SequenceAnchorFromYaml) {
  YAML::Node node;
  node["sequence_anchor"] = "start";
  YamlMap ok(node, "s2s.yaml");
  Seq2SingleOptions o;
  ReadSeq2SingleOptions(ok, &o);
  EXPECT_EQ(o.sequence_anchor, SequenceAnchor::kStart);
  EXPECT_EQ(o.ConfigString(), "seq2single;d=20;l=12;s=1;anchor=start");
  EXPECT_EQ(Seq2SingleOptions().ConfigString(), "seq2single;d=20;l=12;s=1");  // Default: unchanged.
  node["sequence_anchor"] = "ahead";
  YamlMap bad(node, "s2s.yaml");
  try {
    ReadSeq2SingleOptions(bad, &o);
    FAIL() << "an unknown anchor was accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("s2s.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("sequence_anchor"), std::string::npos) << m;
    EXPECT_NE(m.find("one of centre, start, end"), std::string::npos) << m;
  }
}

TEST(Seq2Single, MismatchedChannelsAreInputErrors) {
  std::vector<DenseTensor> a, b;
  MatchTraverse ref = RandomTraverse(3, 2, 2, 8, 1, &a);
  MatchTraverse query = RandomTraverse(2, 2, 2, 4, 2, &b);
  EXPECT_THROW(CheckCompatible(ref, query), InputError);
  MatchTraverse query2 = RandomTraverse(2, 3, 2, 8, 2, &b);
  EXPECT_THROW(CheckCompatible(ref, query2), InputError);
}

TEST(Seq2Single, OptionsCheck) {
  Seq2SingleOptions o;
  o.depth_threshold_m = -3;
  try {
    o.Check();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("depth_threshold_m > 0"), std::string::npos);
  }
}

}  // namespace
}  // namespace janus
