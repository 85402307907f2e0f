// janus bench sweep: what a whole characterisation grid costs against a single cell
// (docs/architecture.md, "the one idea that makes sweeps fast"). Synthetic tensors and
// depths; the cost of one cell is the per-channel distances dist[q][f][k] over its window
// plus one evaluation; the grid reuses the same distances (over the widest window) and
// evaluates every cell from them.
#include <chrono>
#include <cstdio>

#include "apps/commands.h"
#include "core/error.h"
#include "core/rng.h"
#include "matcher/parallel.h"
#include "matcher/seq2single.h"

namespace janus::apps {
namespace {

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct BenchSweepArgs {
  int ref_frames = 200, queries = 200;          // The synthetic traverses' frames.
  int channels = 256, rows = 15, cols = 20;     // Their tensors' shape.
  int top_n = 5, d_values = 10, l_values = 12;  // Candidates per query; the grid's d and l values.
  int threads = 0, repeats = 3;
};

// Synthetic traverse: random non-negative tensors and depths in (0, 120) m.
MatchTraverse Synthetic(int frames, const BenchSweepArgs& a, uint64_t seed,
                        std::vector<std::vector<float>>* storage, bool depth) {
  Rng rng(seed);
  MatchTraverse t;
  t.name = "synthetic";
  storage->resize(frames);
  for (int f = 0; f < frames; ++f) {
    auto& s = (*storage)[f];
    s.resize(static_cast<size_t>(a.rows) * a.cols * a.channels);
    for (auto& v : s) v = static_cast<float>(std::max(0.0, rng.Normal()));
    t.tensors.push_back(TensorView{s.data(), a.rows, a.cols, a.channels, 16});
  }
  ComputeAllKeypoints(&t, a.threads);
  if (depth)
    for (int f = 0; f < frames; ++f) {
      std::vector<float> d(a.channels);
      for (auto& v : d) v = static_cast<float>(rng.Uniform(0.5, 120.0));
      t.keypoint_depth_m.push_back(d);
    }
  return t;
}

}  // namespace

void RegisterBenchSweep(CLI::App* bench) {
  auto a = std::make_shared<BenchSweepArgs>();
  CLI::App* cmd = bench->add_subcommand(
      "sweep", "Benchmark: cost of a d x l grid against a single cell (seq2single)");
  cmd->add_option("--ref-frames", a->ref_frames, "Reference frames");
  cmd->add_option("--queries", a->queries, "Query frames");
  cmd->add_option("--channels", a->channels, "Channels C");
  cmd->add_option("--d-values", a->d_values, "Number of depth thresholds in the grid");
  cmd->add_option("--l-values", a->l_values, "Number of sequence lengths (2, 4, ..., 2n)");
  cmd->add_option("--threads", a->threads, "Worker threads (0 = all cores)");
  cmd->add_option("--repeats", a->repeats, "Repeats (the best is reported)");
  cmd->callback([a] {
    if (a->ref_frames < 1 || a->queries < 1 || a->channels < 1 || a->d_values < 1 ||
        a->l_values < 1 || a->repeats < 1 || a->threads < 0)
      JANUS_INPUT_ERROR("bench sweep: every count must be >= 1 (threads >= 0)");
    std::vector<std::vector<float>> rs, qs;
    const MatchTraverse ref = Synthetic(a->ref_frames, *a, 1, &rs, true);
    const MatchTraverse query = Synthetic(a->queries, *a, 2, &qs, false);
    // Candidates: a fixed seeded top-N per query.
    Rng rng(3);
    std::vector<std::vector<int>> candidates(a->queries);
    for (auto& c : candidates)
      for (int i = 0; i < a->top_n; ++i) c.push_back(rng.UniformInt(0, a->ref_frames - 1));
    const KeypointDepthTable depth = FlattenDepths(ref);
    GridSpec cell, grid;
    cell.depth_thresholds_m = {50};
    cell.seq_lens = {2 * a->l_values};
    cell.frame_skips = {1};
    for (int i = 1; i <= a->d_values; ++i) grid.depth_thresholds_m.push_back(10.0 * i);
    for (int i = 1; i <= a->l_values; ++i) grid.seq_lens.push_back(2 * i);
    grid.frame_skips = {1};

    auto run = [&](const GridSpec& g, double* dist_s, double* eval_s) {
      double best_d = 1e30, best_e = 1e30;
      for (int rep = 0; rep < a->repeats; ++rep) {
        WindowSpec w;
        w.max_seq_len = *std::max_element(g.seq_lens.begin(), g.seq_lens.end());
        w.frame_skips = g.frame_skips;
        auto t0 = std::chrono::steady_clock::now();
        std::vector<QueryDistances> dist(a->queries);
        ParallelFor(a->queries, a->threads, [&](long q) {
          dist[q] = ComputeDistances(ref, query, static_cast<int>(q), candidates[q], w);
        });
        best_d = std::min(best_d, Seconds(t0));
        t0 = std::chrono::steady_clock::now();
        const GridResult r = EvaluateGrid(dist, depth, a->ref_frames, g, a->threads);
        best_e = std::min(best_e, Seconds(t0));
        JANUS_CHECK(r.cells.size() == g.depth_thresholds_m.size() * g.seq_lens.size());
      }
      *dist_s = best_d;
      *eval_s = best_e;
    };
    double cd, ce, gd, ge;
    run(cell, &cd, &ce);
    run(grid, &gd, &ge);
    std::printf("bench sweep: %d reference frames, %d queries, C=%d, %dx%d grid, top-%d, %d thread(s)\n",
                a->ref_frames, a->queries, a->channels, a->rows, a->cols, a->top_n,
                ResolveThreads(a->threads));
    std::printf("  single cell (d=50, l=%d):  distances %.3f s + evaluation %.4f s = %.3f s\n",
                2 * a->l_values, cd, ce, cd + ce);
    std::printf("  grid %d x %d (d x l):      distances %.3f s + evaluation %.4f s = %.3f s\n",
                a->d_values, a->l_values, gd, ge, gd + ge);
    std::printf("  grid / cell: %.2fx for %d cells (%.3f ms per extra cell)\n",
                (gd + ge) / (cd + ce), a->d_values * a->l_values,
                1e3 * (ge - ce) / std::max(1, a->d_values * a->l_values - 1));
  });
}

}  // namespace janus::apps
