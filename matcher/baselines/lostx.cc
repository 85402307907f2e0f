#include "matcher/baselines/lostx.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/dataset.h"
#include "core/error.h"
#include "core/format.h"
#include "core/options.h"
#include "matcher/parallel.h"

namespace janus {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

CellLabels ComputeCellLabels(const cv::Mat& labels, int rows, int cols,
                             const std::vector<int>& classes, const std::string& what) {
  if (labels.type() != CV_8UC1)
    JANUS_INPUT_ERROR(what << ": labels must be a single-channel 8-bit image");
  if (labels.rows < rows || labels.cols < cols)
    JANUS_INPUT_ERROR(what << ": label map " << labels.cols << "x" << labels.rows
                           << " is smaller than the feature grid " << cols << "x" << rows);
  CellLabels out;
  out.rows = rows;
  out.cols = cols;
  out.num_classes = static_cast<int>(classes.size());
  const int n = rows * cols;
  std::vector<std::array<int, 256>> counts(n);
  for (auto& c : counts) c.fill(0);
  std::vector<int> total(n, 0);
  for (int y = 0; y < labels.rows; ++y) {
    const uint8_t* row = labels.ptr<uint8_t>(y);
    const int r = static_cast<int>(static_cast<long>(y) * rows / labels.rows);
    for (int x = 0; x < labels.cols; ++x) {
      const int c = static_cast<int>(static_cast<long>(x) * cols / labels.cols);
      ++counts[r * cols + c][row[x]];
      ++total[r * cols + c];
    }
  }
  out.fraction.assign(static_cast<size_t>(n) * out.num_classes, 0.f);
  out.majority.assign(n, 0);
  for (int i = 0; i < n; ++i) {
    int best = 0;
    for (int id = 1; id < 256; ++id)
      if (counts[i][id] > counts[i][best]) best = id;
    out.majority[i] = static_cast<uint8_t>(best);
    for (int s = 0; s < out.num_classes; ++s)
      out.fraction[static_cast<size_t>(i) * out.num_classes + s] =
          static_cast<float>(counts[i][classes[s]]) / total[i];
  }
  return out;
}

std::vector<float> LostDescriptor(const TensorView& t, const CellLabels& labels) {
  JANUS_CHECK(labels.rows == t.rows && labels.cols == t.cols);
  const int C = t.channels, S = labels.num_classes, n = t.cells();
  std::vector<float> out(static_cast<size_t>(S) * C, 0.f);
  std::vector<double> mu(C), acc(C);
  for (int s = 0; s < S; ++s) {
    // Centre: the mean feature over the class's pixels (each cell weighted by its fraction).
    std::fill(mu.begin(), mu.end(), 0.0);
    double wsum = 0;
    for (int i = 0; i < n; ++i) {
      const float m = labels.fraction[static_cast<size_t>(i) * S + s];
      if (m <= 0) continue;
      wsum += m;
      const float* x = t.Cell(i);
      for (int k = 0; k < C; ++k) mu[k] += m * x[k];
    }
    if (wsum <= 0) continue;  // Class absent: zero block.
    for (int k = 0; k < C; ++k) mu[k] /= wsum;
    // Probability-weighted sum of absolute residuals.
    std::fill(acc.begin(), acc.end(), 0.0);
    for (int i = 0; i < n; ++i) {
      const float m = labels.fraction[static_cast<size_t>(i) * S + s];
      if (m <= 0) continue;
      const float* x = t.Cell(i);
      for (int k = 0; k < C; ++k) acc[k] += m * std::abs(x[k] - mu[k]);
    }
    double norm = 0;
    for (int k = 0; k < C; ++k) norm += acc[k] * acc[k];
    norm = std::sqrt(norm);
    if (norm <= 0) continue;
    for (int k = 0; k < C; ++k) out[static_cast<size_t>(s) * C + k] = static_cast<float>(acc[k] / norm);
  }
  return out;
}

double CosineDistance(const std::vector<float>& a, const std::vector<float>& b) {
  JANUS_CHECK(a.size() == b.size());
  double ab = 0, aa = 0, bb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ab += static_cast<double>(a[i]) * b[i];
    aa += static_cast<double>(a[i]) * a[i];
    bb += static_cast<double>(b[i]) * b[i];
  }
  if (aa <= 0 || bb <= 0) return 1.0;
  return 1.0 - ab / std::sqrt(aa * bb);
}

double LayoutScore(const std::vector<float>& d, const std::vector<float>& x_ref,
                   const std::vector<float>& x_query, int width, bool mirror_query) {
  JANUS_CHECK(d.size() == x_ref.size() && d.size() == x_query.size());
  if (d.empty()) return 1.0;
  const float dmax = *std::max_element(d.begin(), d.end());
  std::vector<float> u(d.size()), v(d.size());
  for (size_t i = 0; i < d.size(); ++i) {
    const float w = dmax - d[i];
    const float xq = mirror_query ? static_cast<float>(width - 1) - x_query[i] : x_query[i];
    u[i] = w * x_ref[i];
    v[i] = w * xq;
  }
  return CosineDistance(u, v);
}

// ---------------------------------------------------------------------------------- LoST-X

void LostXOptions::Check() const {
  JANUS_CHECK_OPTION(LostXOptions, classes.size(), !classes.empty());
  for (int c : classes) JANUS_CHECK_OPTION(LostXOptions, c, c >= 0 && c <= 255);
  JANUS_CHECK_OPTION(LostXOptions, threads, threads >= 0);
}

std::string LostXOptions::ConfigString() const {
  std::ostringstream s;
  s << (layout_check ? "lostx" : "lostx_no_layout") << ";classes=";
  for (size_t i = 0; i < classes.size(); ++i) s << (i ? "," : "") << classes[i];
  s << ";semantic_filter=" << semantic_filter << ";mirror_query_x=" << mirror_query_x;
  return s.str();
}

LostXMatcher::LostXMatcher(const LostXOptions& options) : options_(options) { options_.Check(); }

void LostXMatcher::PrepareSide(const MatchTraverse& t, Side* side) const {
  if (!t.dataset)
    JANUS_INPUT_ERROR(t.name << ": LoST-X needs semantic label maps, but the traverse has no "
                             "dataset (imported features without labels)");
  if (!t.dataset->HasLabels(t.traverse, t.camera))
    JANUS_INPUT_ERROR((t.dataset->root() / t.traverse / t.camera / "labels").string()
                      << ": LoST-X needs semantic label maps (missing)");
  const int n = t.num_frames();
  side->labels.assign(n, CellLabels());
  side->lost.assign(n, {});
  ParallelFor(n, options_.threads, [&](long f) {
    const int fi = static_cast<int>(f);
    const TensorView& tensor = t.tensors[f];
    side->labels[f] =
        ComputeCellLabels(t.dataset->ReadLabels(t.traverse, t.camera, fi), tensor.rows,
                          tensor.cols, options_.classes,
                          t.dataset->LabelsPath(t.traverse, t.camera, fi).string());
    side->lost[f] = LostDescriptor(tensor, side->labels[f]);
  });
}

void LostXMatcher::Prepare(const MatchContext& context) {
  PlaceMatcher::Prepare(context);
  PrepareSide(*context.reference, &ref_);
  PrepareSide(*context.query, &query_);
}

double LostXMatcher::ScorePair(int q, int r) const {
  const MatchTraverse& R = *context_.reference;
  const MatchTraverse& Q = *context_.query;
  const TensorView& tr = R.tensors[r];
  const TensorView& tq = Q.tensors[q];
  const FrameKeypoints& kr = R.keypoints[r];
  const FrameKeypoints& kq = Q.keypoints[q];
  const int C = kr.channels;  // Keypoints.
  std::vector<float> dist(C);
  KeypointDistances(tq, kq, tr, kr, dist.data());
  std::vector<float> d, xr, xq;
  for (int k = 0; k < C; ++k) {
    if (options_.semantic_filter &&
        ref_.labels[r].majority[kr.cell[k]] != query_.labels[q].majority[kq.cell[k]])
      continue;
    d.push_back(dist[k]);
    xr.push_back(static_cast<float>(kr.Col(k)));
    xq.push_back(static_cast<float>(kq.Col(k)));
  }
  if (d.empty()) return kInf;  // No keypoint survives the semantic filter: no evidence.
  if (!options_.layout_check) {
    double sum = 0;
    for (float v : d) sum += v;
    return sum / static_cast<double>(d.size());
  }
  const double layout = LayoutScore(d, xr, xq, tq.cols, options_.mirror_query_x);
  return layout * CosineDistance(ref_.lost[r], query_.lost[q]);
}

std::vector<double> LostXMatcher::Score(int query, const std::vector<int>& candidates) const {
  std::vector<double> scores(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) scores[i] = ScorePair(query, candidates[i]);
  return scores;
}

// ----------------------------------------------------------------------- seq2single+layout

void Seq2SingleLayoutOptions::Check() const {
  seq2single.Check();
  // Its score is the paper's (ComputeDistances below); a global term would be silently lost.
  if (seq2single.global_weight != 0)
    throw OptionViolation("Seq2SingleLayoutOptions", "global_weight", ShortestDouble(seq2single.global_weight),
                          "seq2single+layout has no global term: global_weight 0");
}

std::string Seq2SingleLayoutOptions::ConfigString() const {
  return seq2single.ConfigString() + ";layout;mirror_query_x=" + (mirror_query_x ? "1" : "0");
}

Seq2SingleLayoutMatcher::Seq2SingleLayoutMatcher(const Seq2SingleLayoutOptions& options)
    : options_(options) {
  options_.Check();
}

void Seq2SingleLayoutMatcher::Prepare(const MatchContext& context) {
  PlaceMatcher::Prepare(context);
  depth_ = FlattenDepths(*context.reference);
}

std::vector<double> Seq2SingleLayoutMatcher::Score(int query,
                                                   const std::vector<int>& candidates) const {
  const Seq2SingleOptions& o = options_.seq2single;
  const MatchTraverse& R = *context_.reference;
  const MatchTraverse& Q = *context_.query;
  WindowSpec w;
  w.max_seq_len = o.seq_len;
  w.frame_skips = {o.frame_skip};
  w.anchor = o.sequence_anchor;
  const QueryDistances qd = ComputeDistances(R, Q, query, candidates, w);
  const int C = qd.channels, nref = R.num_frames();
  const FrameKeypoints& kq = Q.keypoints[query];
  const int width = Q.tensors[query].cols;
  std::vector<double> scores(candidates.size(), kInf);
  std::vector<float> best(C);
  std::vector<int> best_frame(C);
  for (size_t n = 0; n < candidates.size(); ++n) {
    std::fill(best.begin(), best.end(), std::numeric_limits<float>::infinity());
    std::fill(best_frame.begin(), best_frame.end(), -1);
    for (int off : SequenceOffsets(o.seq_len, o.frame_skip, o.sequence_anchor)) {
      const int f = candidates[n] + off;
      if (f < 0 || f >= nref) continue;
      const int row = qd.RowOf(f);
      JANUS_CHECK(row >= 0);
      const float* dist = qd.dist.data() + static_cast<size_t>(row) * C;
      const float* depth = depth_.empty() ? nullptr : depth_.data() + static_cast<size_t>(f) * C;
      for (int k = 0; k < C; ++k) {
        if (depth && !(depth[k] > 0 && depth[k] < o.depth_threshold_m)) continue;
        if (dist[k] < best[k]) {  // Strict: the earliest frame of the sequence wins ties.
          best[k] = dist[k];
          best_frame[k] = f;
        }
      }
    }
    std::vector<float> d, xr, xq;
    for (int k = 0; k < C; ++k) {
      if (best_frame[k] < 0) continue;
      d.push_back(best[k]);
      xr.push_back(static_cast<float>(R.keypoints[best_frame[k]].Col(k)));
      xq.push_back(static_cast<float>(kq.Col(k)));
    }
    if (d.empty()) continue;
    double mean = 0;
    for (float v : d) mean += v;
    mean /= static_cast<double>(d.size());
    scores[n] = mean * LayoutScore(d, xr, xq, width, options_.mirror_query_x);
  }
  return scores;
}

// --------------------------------------------------------------------------- registration

void ReadLostXOptions(YamlMap& map, LostXOptions* o) {
  map.Get("classes", &o->classes);
  map.Get("semantic_filter", &o->semantic_filter);
  map.Get("mirror_query_x", &o->mirror_query_x);
  map.Get("threads", &o->threads);
  map.Finish();
  CheckAt(map, [&] { o->Check(); });
}

void ReadSeq2SingleLayoutOptions(YamlMap& map, Seq2SingleLayoutOptions* o) {
  map.Get("mirror_query_x", &o->mirror_query_x);
  // The remaining keys are seq2single's (ReadSeq2SingleOptions calls Finish()).
  ReadSeq2SingleOptions(map, &o->seq2single);
}

}  // namespace janus
