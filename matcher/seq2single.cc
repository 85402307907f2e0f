#include "matcher/seq2single.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/format.h"
#include "core/options.h"
#include "matcher/parallel.h"

namespace janus {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

void Seq2SingleOptions::Check() const {
  JANUS_CHECK_OPTION(Seq2SingleOptions, depth_threshold_m, depth_threshold_m > 0);
  JANUS_CHECK_OPTION(Seq2SingleOptions, seq_len, seq_len >= 1 && seq_len <= kMaxSeqLen);
  JANUS_CHECK_OPTION(Seq2SingleOptions, frame_skip, frame_skip >= 1 && frame_skip <= kMaxFrameSkip);
  JANUS_CHECK_OPTION(Seq2SingleOptions, threads, threads >= 0);
  CheckGlobalWeight("Seq2SingleOptions", global_weight);
}

std::string Seq2SingleOptions::ConfigString() const {
  std::ostringstream s;
  s << "seq2single;d=" << depth_threshold_m << ";l=" << seq_len << ";s=" << frame_skip;
  if (sequence_anchor != SequenceAnchor::kCentre) s << ";anchor=" << SequenceAnchorName(sequence_anchor);
  if (global_weight != 0) s << ";g=" << global_weight;
  return s.str();
}

void ReadSeq2SingleOptions(YamlMap& map, Seq2SingleOptions* o) {
  map.Get("depth_threshold_m", &o->depth_threshold_m);
  map.Get("seq_len", &o->seq_len);
  map.Get("frame_skip", &o->frame_skip);
  GetSequenceAnchor(map, "sequence_anchor", &o->sequence_anchor);
  map.Get("threads", &o->threads);
  map.Get("global_weight", &o->global_weight);
  map.Finish();
  CheckAt(map, [&] { o->Check(); });
}

void GetSequenceAnchor(YamlMap& map, const std::string& key, SequenceAnchor* anchor) {
  std::string name = SequenceAnchorName(*anchor);
  map.Get(key, &name);
  if (!ParseSequenceAnchor(name, anchor)) map.Fail(key, "'" + name + "' is not " + kSequenceAnchorConstraint);
}

Seq2SingleOptions Seq2SingleOptionsOf(const SequenceCell& cell) {
  Seq2SingleOptions o;
  o.depth_threshold_m = cell.depth_threshold_m;
  o.seq_len = cell.seq_len;
  o.frame_skip = cell.frame_skip;
  o.sequence_anchor = cell.anchor;
  o.threads = cell.threads;
  o.global_weight = cell.global_weight;
  return o;
}

std::vector<int> SequenceOffsets(int l, int s, SequenceAnchor anchor) {
  JANUS_CHECK(l >= 1 && s >= 1 && l <= kMaxSeqLen && s <= kMaxFrameSkip);
  int first = -(l / 2);  // centre: [-floor(l/2), ceil(l/2))
  if (anchor == SequenceAnchor::kStart) first = 0;
  if (anchor == SequenceAnchor::kEnd) first = -(l - 1);
  std::vector<int> out;
  for (int j = first; j < first + l; ++j) out.push_back(j * s);  // |j * s| <= 1e8
  return out;
}

int SequenceOffsetAdded(int l, int s, SequenceAnchor anchor) {
  JANUS_CHECK(l >= 1 && s >= 1 && l <= kMaxSeqLen && s <= kMaxFrameSkip);
  switch (anchor) {
    case SequenceAnchor::kStart: return (l - 1) * s;
    case SequenceAnchor::kEnd: return -(l - 1) * s;
    case SequenceAnchor::kCentre: break;
  }
  // [-floor(l/2), ceil(l/2)) grows from l - 1 by +(l-1)/2 when l - 1 is even, -(l/2) when odd.
  return ((l - 1) % 2 == 0 ? (l - 1) / 2 : -(l / 2)) * s;
}

int QueryDistances::RowOf(int frame) const {
  auto it = std::lower_bound(frames.begin(), frames.end(), frame);
  if (it == frames.end() || *it != frame) return -1;
  return static_cast<int>(it - frames.begin());
}

QueryDistances ComputeDistances(const MatchTraverse& ref, const MatchTraverse& query, int q,
                                const std::vector<int>& candidates, const WindowSpec& windows,
                                double only_below_depth_m) {
  JANUS_CHECK(q >= 0 && q < query.num_frames());
  QueryDistances qd;
  qd.query = q;
  qd.candidates = candidates;
  const TensorView& qt = query.tensors[q];
  qd.channels = qt.KeypointChannels();  // One distance per keypoint.
  const int nref = ref.num_frames();
  std::vector<int> offsets;
  for (int s : windows.frame_skips) {
    const auto o = SequenceOffsets(windows.max_seq_len, s, windows.anchor);
    offsets.insert(offsets.end(), o.begin(), o.end());
  }
  for (int r : candidates) {
    if (r < 0 || r >= nref)
      JANUS_INPUT_ERROR(query.name << " query " << q << ": candidate " << r
                                   << " is not a frame of the reference (" << nref << " frames)");
    for (int o : offsets)
      if (r + o >= 0 && r + o < nref) qd.frames.push_back(r + o);
  }
  std::sort(qd.frames.begin(), qd.frames.end());
  qd.frames.erase(std::unique(qd.frames.begin(), qd.frames.end()), qd.frames.end());
  qd.dist.resize(qd.frames.size() * static_cast<size_t>(qd.channels));
  for (size_t i = 0; i < qd.frames.size(); ++i) {
    const int f = qd.frames[i];
    const bool skip = std::isfinite(only_below_depth_m) && ref.has_depth();
    KeypointDistances(qt, query.keypoints[q], ref.tensors[f], ref.keypoints[f],
                      qd.dist.data() + i * qd.channels,
                      skip ? ref.keypoint_depth_m[f].data() : nullptr, only_below_depth_m);
  }
  return qd;
}

KeypointDepthTable FlattenDepths(const MatchTraverse& ref) {
  KeypointDepthTable t;
  if (!ref.has_depth()) return t;
  for (const auto& d : ref.keypoint_depth_m) t.insert(t.end(), d.begin(), d.end());
  return t;
}

namespace {

// Running per-channel minimum over the kept keypoints of added frames.
struct RunningMin {
  std::vector<float> minv;
  explicit RunningMin(int C) : minv(C, std::numeric_limits<float>::infinity()) {}
  // `offset` is added to every distance of the frame (the global term; 0 without one).
  void Add(const float* dist, const float* depth, double d, float offset = 0) {
    const int C = static_cast<int>(minv.size());
    if (!depth) {
      for (int k = 0; k < C; ++k) minv[k] = std::min(minv[k], dist[k] + offset);
      return;
    }
    for (int k = 0; k < C; ++k)
      if (depth[k] > 0 && depth[k] < d) minv[k] = std::min(minv[k], dist[k] + offset);
  }
  double Mean() const {
    double sum = 0;
    long n = 0;
    for (float v : minv)
      if (v != std::numeric_limits<float>::infinity()) {
        sum += v;
        ++n;
      }
    return n == 0 ? kInf : sum / static_cast<double>(n);
  }
};

const float* FrameDepth(const KeypointDepthTable& depth, int f, int C) {
  return depth.empty() ? nullptr : depth.data() + static_cast<size_t>(f) * C;
}

float FrameOffset(const QueryDistances& qd, int row) {
  return qd.frame_offset.empty() ? 0.0f : qd.frame_offset[row];
}

}  // namespace

double ScoreCandidate(const QueryDistances& qd, int r, const KeypointDepthTable& depth, int nref,
                      double d, int l, int s, SequenceAnchor anchor) {
  const int C = qd.channels;
  JANUS_CHECK(depth.empty() || depth.size() == static_cast<size_t>(nref) * C);
  RunningMin m(C);
  for (int o : SequenceOffsets(l, s, anchor)) {
    const int f = r + o;
    if (f < 0 || f >= nref) continue;
    const int row = qd.RowOf(f);
    JANUS_CHECK_MSG(row >= 0, "frame " << f << " outside the precomputed windows");
    m.Add(qd.dist.data() + static_cast<size_t>(row) * C, FrameDepth(depth, f, C), d, FrameOffset(qd, row));
  }
  return m.Mean();
}

void CheckGlobalWeight(const char* owner, double g) {
  if (!(std::isfinite(g) && g >= 0 && g <= kMaxGlobalWeight))
    throw OptionViolation(owner, "global_weight", ShortestDouble(g),
                          "global_weight finite and in [0, " + ShortestDouble(kMaxGlobalWeight) + "]");
}

void SetGlobalTerm(const GlobalDescriptors& ref, const GlobalDescriptors& query, double g, QueryDistances* qd) {
  CheckGlobalWeight("Seq2SingleOptions", g);
  qd->frame_offset.clear();
  if (g == 0) return;
  if (ref.rows.cols() != query.rows.cols())
    JANUS_INPUT_ERROR("seq2single global term: the reference's descriptors (" << ref.source << ") have "
                                                                              << ref.rows.cols()
                                                                              << " dimensions, the query's ("
                                                                              << query.source << ") "
                                                                              << query.rows.cols());
  if (qd->query < 0 || qd->query >= query.rows.rows())
    JANUS_INPUT_ERROR("seq2single global term: query " << qd->query << " has no descriptor in " << query.source
                                                       << " (" << query.rows.rows() << " rows)");
  qd->frame_offset.resize(qd->frames.size());
  const auto q = query.rows.row(qd->query);
  for (size_t i = 0; i < qd->frames.size(); ++i) {
    const int f = qd->frames[i];
    if (f < 0 || f >= ref.rows.rows())
      JANUS_INPUT_ERROR("seq2single global term: reference frame " << f << " has no descriptor in " << ref.source
                                                                   << " (" << ref.rows.rows() << " rows)");
    // In double, then rounded once: the same value whatever the thread count.
    double dot = 0;
    for (Eigen::Index j = 0; j < q.size(); ++j) dot += static_cast<double>(q[j]) * ref.rows(f, j);
    qd->frame_offset[i] = static_cast<float>(g * (1.0 - dot));
  }
}

void GridSpec::Check() const {
  JANUS_CHECK_OPTION(GridSpec, depth_thresholds_m.size(), !depth_thresholds_m.empty());
  JANUS_CHECK_OPTION(GridSpec, seq_lens.size(), !seq_lens.empty());
  JANUS_CHECK_OPTION(GridSpec, frame_skips.size(), !frame_skips.empty());
  for (double d : depth_thresholds_m) JANUS_CHECK_OPTION(GridSpec, d, d > 0);
  for (int l : seq_lens) JANUS_CHECK_OPTION(GridSpec, l, l >= 1 && l <= kMaxSeqLen);
  for (int s : frame_skips) JANUS_CHECK_OPTION(GridSpec, s, s >= 1 && s <= kMaxFrameSkip);
}

GridResult EvaluateGrid(const std::vector<QueryDistances>& distances,
                        const KeypointDepthTable& depth, int nref, const GridSpec& grid,
                        int threads) {
  grid.Check();
  GridResult result;
  result.spec = grid;
  const size_t D = grid.depth_thresholds_m.size(), L = grid.seq_lens.size(),
               S = grid.frame_skips.size();
  result.cells.assign(D * L * S, std::vector<MatchResult>(distances.size()));
  const int lmax = *std::max_element(grid.seq_lens.begin(), grid.seq_lens.end());
  ParallelFor(static_cast<long>(distances.size()), threads, [&](long qi) {
    const QueryDistances& qd = distances[qi];
    const int C = qd.channels;
    const size_t N = qd.candidates.size();
    // scores[cell][candidate]
    std::vector<std::vector<double>> scores(D * L * S, std::vector<double>(N, kInf));
    for (size_t id = 0; id < D; ++id)
      for (size_t is = 0; is < S; ++is) {
        const double d = grid.depth_thresholds_m[id];
        const int s = grid.frame_skips[is];
        for (size_t n = 0; n < N; ++n) {
          const int r = qd.candidates[n];
          RunningMin m(C);
          // The window of length l is the one of length l - 1 and one more offset.
          for (int l = 1; l <= lmax; ++l) {
            const long long fl = r + static_cast<long long>(SequenceOffsetAdded(l, s, grid.anchor));
            if (fl >= 0 && fl < nref) {
              const int f = static_cast<int>(fl);
              const int row = qd.RowOf(f);
              JANUS_CHECK_MSG(row >= 0, "frame " << f << " outside the precomputed windows");
              m.Add(qd.dist.data() + static_cast<size_t>(row) * C, FrameDepth(depth, f, C), d,
                    FrameOffset(qd, row));
            }
            for (size_t il = 0; il < L; ++il)
              if (grid.seq_lens[il] == l) scores[(id * L + il) * S + is][n] = m.Mean();
          }
        }
      }
    for (size_t c = 0; c < scores.size(); ++c)
      result.cells[c][qi] = Decide(qd.query, qd.candidates, scores[c]);
  });
  return result;
}

Seq2SingleMatcher::Seq2SingleMatcher(const Seq2SingleOptions& options) : options_(options) {
  options_.Check();
}

void Seq2SingleMatcher::Prepare(const MatchContext& context) {
  PlaceMatcher::Prepare(context);
  depth_ = FlattenDepths(*context.reference);
}

std::vector<double> Seq2SingleMatcher::Score(int query, const std::vector<int>& candidates) const {
  WindowSpec w;
  w.max_seq_len = options_.seq_len;
  w.frame_skips = {options_.frame_skip};
  w.anchor = options_.sequence_anchor;
  QueryDistances qd = ComputeDistances(*context_.reference, *context_.query, query, candidates, w,
                                       options_.depth_threshold_m);
  if (options_.global_weight > 0) {
    if (!context_.reference_global || !context_.query_global)
      JANUS_INPUT_ERROR("seq2single global_weight " << options_.global_weight
                                                    << " needs the retrieval's global descriptors, and this "
                                                       "run has none");
    SetGlobalTerm(*context_.reference_global, *context_.query_global, options_.global_weight, &qd);
  }
  std::vector<double> scores(candidates.size());
  for (size_t n = 0; n < candidates.size(); ++n)
    scores[n] = ScoreCandidate(qd, candidates[n], depth_, context_.reference->num_frames(),
                               options_.depth_threshold_m, options_.seq_len,
                               options_.frame_skip, options_.sequence_anchor);
  return scores;
}

}  // namespace janus
