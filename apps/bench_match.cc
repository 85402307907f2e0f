// janus bench match: time per query of seq2single at the paper's dimensions on synthetic
// tensors, against a straightforward implementation of the same equations.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "apps/commands.h"
#include "core/error.h"
#include "core/rng.h"
#include "matcher/parallel.h"
#include "matcher/seq2single.h"

namespace janus::apps {

namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The straightforward form (paper III-C/D read literally, per query): for every candidate
// and every frame of its sequence, find each channel's argmax in both tensors, build and
// normalise both descriptors, take the cosine distance, filter by depth, min over the
// sequence, mean over channels. Nothing is cached across frames, candidates or queries.
double StraightforwardScore(const TensorView& q, const std::vector<TensorView>& ref,
                            const std::vector<std::vector<float>>& depth, int r, double d, int l, int s) {
  const int C = q.channels, cells = q.cells(), nref = static_cast<int>(ref.size());
  std::vector<double> minv(C, std::numeric_limits<double>::infinity());
  std::vector<double> qd(C), rd(C);
  for (int j = -(l / 2); j < (l + 1) / 2; ++j) {
    const int f = r + j * s;
    if (f < 0 || f >= nref) continue;
    for (int k = 0; k < C; ++k) {
      int qa = 0, ra = 0;
      for (int i = 1; i < cells; ++i) {
        if (q.Cell(i)[k] > q.Cell(qa)[k]) qa = i;
        if (ref[f].Cell(i)[k] > ref[f].Cell(ra)[k]) ra = i;
      }
      const float dep = depth[f][k];
      if (!(dep > 0 && dep < d)) continue;
      double nq = 0, nr = 0, dot = 0;
      for (int c = 0; c < C; ++c) {
        qd[c] = q.Cell(qa)[c];
        rd[c] = ref[f].Cell(ra)[c];
        nq += qd[c] * qd[c];
        nr += rd[c] * rd[c];
      }
      for (int c = 0; c < C; ++c) dot += (qd[c] / std::sqrt(nq)) * (rd[c] / std::sqrt(nr));
      minv[k] = std::min(minv[k], 1 - dot);
    }
  }
  double sum = 0;
  int n = 0;
  for (double v : minv)
    if (std::isfinite(v)) sum += v, ++n;
  return n ? sum / n : std::numeric_limits<double>::infinity();
}

long PeakRssMb() {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss / 1024;
}

}  // namespace

void RegisterBenchMatch(CLI::App* bench) {
  CLI::App* cmd = bench->add_subcommand("match", "Benchmark: time per query of seq2single at the paper's dimensions");
  struct Args {
    int channels = 2048, rows = 20, cols = 31, top_n = 5, seq_len = 12;
    int ref_frames = 200, queries = 40, straightforward_queries = 2, threads = 0;
    double depth_threshold = 20;
    unsigned long long seed = 1;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("--channels", a->channels, "C (default 2048)");
  cmd->add_option("--rows", a->rows, "Grid rows (default 20)");
  cmd->add_option("--cols", a->cols, "Grid cols (default 31)");
  cmd->add_option("--top-n", a->top_n, "N (default 5)");
  cmd->add_option("--seq-len", a->seq_len, "l (default 12)");
  cmd->add_option("--ref-frames", a->ref_frames, "Reference frames held in memory (default 200)");
  cmd->add_option("--queries", a->queries, "Queries timed (default 40)");
  cmd->add_option("--straightforward-queries", a->straightforward_queries, "Queries timed with the straightforward form (default 2)");
  cmd->add_option("--threads", a->threads, "All-threads run: thread count (default all cores)");
  cmd->add_option("--seed", a->seed, "Seed of the synthetic tensors");
  cmd->callback([a] {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    const int C = a->channels, R = a->rows, K = a->cols, nref = a->ref_frames, nq = a->queries;
    if (C < 1 || R < 1 || K < 1 || nref < 1 || nq < 1) JANUS_INPUT_ERROR("bench match: sizes must be >= 1");
    if (a->top_n < 1 || a->top_n > 7 || nref < 7)
      JANUS_INPUT_ERROR("bench match: --top-n must be in [1, 7] and --ref-frames >= 7 (candidates are drawn within +-3 frames)");
    std::printf("seq2single bench: C=%d grid %dx%d N=%d l=%d d=%g m, %d reference frames, %d queries\n",
                C, R, K, a->top_n, a->seq_len, a->depth_threshold, nref, nq);
    // Synthetic conv5-like tensors: ReLU of Gaussian noise (about half zeros).
    const double t0 = Now();
    std::vector<DenseTensor> ref_t(nref), q_t(nq);
    auto fill = [&](DenseTensor* t, uint64_t seed) {
      *t = DenseTensor(R, K, C);
      Rng rng(seed);
      for (auto& v : t->data) v = static_cast<float>(std::max(0.0, rng.Normal()));
    };
    ParallelFor(nref, 0, [&](long f) { fill(&ref_t[f], DeriveSeed(a->seed, "ref" + std::to_string(f))); });
    ParallelFor(nq, 0, [&](long f) { fill(&q_t[f], DeriveSeed(a->seed, "query" + std::to_string(f))); });
    MatchTraverse ref, query;
    ref.name = "synthetic reference";
    query.name = "synthetic query";
    for (auto& t : ref_t) ref.tensors.push_back(t.View());
    for (auto& t : q_t) query.tensors.push_back(t.View());
    Rng rng(DeriveSeed(a->seed, "depth"));
    ref.keypoint_depth_m.assign(nref, std::vector<float>(C));
    for (auto& d : ref.keypoint_depth_m)
      for (auto& v : d) v = static_cast<float>(rng.Uniform(0, 40));
    // Candidates: N distinct frames within +-3 of a true place (as retrieval returns).
    Retrieval retrieval;
    retrieval.top_n = a->top_n;
    for (int q = 0; q < nq; ++q) {
      // The true place lies at least 3 frames from either end, so 7 frames are available.
      const int truth = rng.UniformInt(std::min(3, nref - 1), std::max(0, nref - 4));
      std::vector<int> c;
      while (static_cast<int>(c.size()) < a->top_n) {
        const int r = std::clamp(truth + rng.UniformInt(-3, 3), 0, nref - 1);
        if (std::find(c.begin(), c.end(), r) == c.end()) c.push_back(r);
      }
      retrieval.candidates.push_back(c);
      retrieval.distances.push_back(std::vector<float>(a->top_n, 0));
    }
    std::printf("synthetic data: %.1f s\n", Now() - t0);
    // Per-frame state, computed once per frame (never per query).
    double t1 = Now();
    ComputeAllKeypoints(&ref, 0);
    ComputeAllKeypoints(&query, 0);
    const double per_frame_ms = (Now() - t1) * 1000 / (nref + nq);
    std::printf("per-frame keypoints (argmax + norms), all threads: %.2f ms per frame\n", per_frame_ms);

    Seq2SingleOptions o;
    o.depth_threshold_m = a->depth_threshold;
    o.seq_len = a->seq_len;
    Seq2SingleMatcher matcher(o);
    MatchContext ctx{&ref, &query, &retrieval};
    const int threads = ResolveThreads(a->threads);
    std::vector<MatchResult> r1, rn;
    t1 = Now();
    r1 = MatchAll(matcher, ctx, 1);
    const double one_ms = (Now() - t1) * 1000 / nq;
    t1 = Now();
    rn = MatchAll(matcher, ctx, threads);
    const double all_ms = (Now() - t1) * 1000 / nq;
    bool identical = true;
    for (int q = 0; q < nq; ++q) identical &= r1[q].scores == rn[q].scores && r1[q].match == rn[q].match;
    std::printf("janus seq2single: %.2f ms/query on 1 thread, %.2f ms/query on %d threads; results identical: %s\n",
                one_ms, all_ms, threads, identical ? "yes" : "NO");

    // Straightforward form on the first queries (one thread).
    const int ns = std::min(nq, std::max(1, a->straightforward_queries));
    t1 = Now();
    double max_diff = 0;
    for (int q = 0; q < ns; ++q)
      for (size_t n = 0; n < retrieval.candidates[q].size(); ++n) {
        const double s = StraightforwardScore(query.tensors[q], ref.tensors, ref.keypoint_depth_m,
                                              retrieval.candidates[q][n], o.depth_threshold_m, o.seq_len, 1);
        max_diff = std::max(max_diff, std::abs(s - r1[q].scores[n]));
      }
    const double sf_ms = (Now() - t1) * 1000 / ns;
    std::printf("straightforward: %.1f ms/query on 1 thread (%d queries); max |score difference| %.2g\n",
                sf_ms, ns, max_diff);
    std::printf("speed-up: %.1fx (1 thread), %.1fx (%d threads)\n", sf_ms / one_ms, sf_ms / all_ms, threads);

    // The sweep form: dist once, then a 10 x 12 x 3 grid.
    WindowSpec w;
    w.max_seq_len = 12;
    w.frame_skips = {1, 2, 4};
    t1 = Now();
    std::vector<QueryDistances> dists(nq);
    ParallelFor(nq, threads, [&](long q) {
      dists[q] = ComputeDistances(ref, query, static_cast<int>(q), retrieval.candidates[q], w);
    });
    const double dist_ms = (Now() - t1) * 1000 / nq;
    GridSpec grid;
    grid.depth_thresholds_m = {5, 10, 15, 20, 25, 30, 35, 40, 50, 1e9};
    for (int l = 1; l <= 12; ++l) grid.seq_lens.push_back(l);
    grid.frame_skips = {1, 2, 4};
    t1 = Now();
    const GridResult g = EvaluateGrid(dists, FlattenDepths(ref), nref, grid, threads);
    const double grid_ms = (Now() - t1) * 1000 / nq;
    std::printf("sweep form (%d threads): dist for l<=12, s in {1,2,4}: %.2f ms/query; 10x12x3 grid from it: %.2f ms/query (%zu cells)\n",
                threads, dist_ms, grid_ms, g.cells.size());

    const double tensor_mb = static_cast<double>(R) * K * C * 4 / 1e6;
    const double state_kb = (C * 4.0 + R * K * 4.0 + C * 4.0) / 1e3;
    std::printf("memory: tensor %.2f MB per frame (2000 reference frames: %.1f GB, memory-mapped from the "
                "feature store); per-frame keypoint state %.1f KB (2000 frames: %.1f MB); peak RSS of this run %ld MB\n",
                tensor_mb, tensor_mb * 2000 / 1e3, state_kb, state_kb * 2000 / 1e3, PeakRssMb());
  });
}

}  // namespace janus::apps
