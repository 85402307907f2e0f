#include "experiments/oracle_bound.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

#include "analysis/chance.h"
#include "analysis/ground_truth.h"
#include "core/error.h"
#include "core/format.h"
#include "core/io.h"
#include "core/progress.h"
#include "core/rng.h"
#include "matcher/feature_extractor.h"
#include "matcher/keypoints.h"
#include "matcher/learned_features.h"
#include "matcher/learned_model.h"
#include "matcher/parallel.h"
#include "matcher/seq2single.h"

namespace janus {
namespace {

// One traverse camera with everything the study compares.
struct StudyFrames {
  std::vector<DenseTensor> features, oracle, features_kp_oracle;
  std::vector<FrameKeypoints> k_features, k_oracle, k_features_kp_oracle;
  std::vector<std::vector<Eigen::Vector3d>> cell_points;
  std::vector<std::vector<float>> depth_features, depth_oracle;  // GT keypoint depths.
  std::vector<std::vector<float>> global;
  int size() const { return static_cast<int>(features.size()); }
};

// Keypoints at given cells (channel k at cells[k]) with the norms of `tensor`.
FrameKeypoints KeypointsAtCells(const DenseTensor& tensor, const std::vector<int32_t>& cells) {
  FrameKeypoints k = ComputeKeypoints(tensor.View());
  k.cell = cells;
  for (size_t i = 0; i < k.order.size(); ++i) k.order[i] = static_cast<int32_t>(i);
  std::stable_sort(k.order.begin(), k.order.end(),
                   [&](int32_t a, int32_t b) { return k.cell[a] < k.cell[b]; });
  return k;
}

StudyFrames LoadFrames(const Dataset& dataset, const TraverseCamera& tc, const LearnedModel& model,
                       const OracleCode& code, const OracleBoundOptions& options,
                       bool exchange_halves) {
  const std::string what = tc.traverse + "/" + tc.camera;
  if (!dataset.HasDepth(tc.traverse, tc.camera))
    JANUS_INPUT_ERROR(dataset.root().string() << ": " << what
                      << " has no depth: the oracle bound needs GT depth, poses and calibration");
  const int n = dataset.ReadTraverse(tc.traverse).num_frames;
  StudyFrames f;
  f.features.resize(n);
  f.oracle.resize(n);
  f.features_kp_oracle.resize(n);
  f.k_features.resize(n);
  f.k_oracle.resize(n);
  f.k_features_kp_oracle.resize(n);
  f.cell_points.resize(n);
  f.depth_features.resize(n);
  f.depth_oracle.resize(n);
  f.global.resize(n);
  Progress progress("oracle bound: " + what, n);
  ParallelFor(n, options.threads, [&](long i) {
    const int frame = static_cast<int>(i);
    const CovisibilityView view = DatasetView(dataset, tc.traverse, tc.camera, frame);
    const cv::Mat rgb = dataset.ReadRgb(tc.traverse, tc.camera, frame);
    f.features[i] = model.Extract(rgb);
    if (model.GlobalFromImage()) {
      const TensorView tensor = f.features[i].View();  // A fused head's tensor part: no second trunk pass.
      f.global[i] = model.GlobalOfImage(rgb, &tensor);
      if (exchange_halves) model.ExchangeHalves(f.global[i].data());
      f.global[i] = model.RetrievalDescriptor(std::move(f.global[i]), model.TooDark(rgb));
    } else {
      f.global[i] = model.RetrievalDescriptor(model.Global(f.features[i].View()), false);
    }
    f.oracle[i] = OracleTensor(view, f.features[i].rows, f.features[i].cols, code,
                               options.max_depth_m, &f.cell_points[i]);
    f.k_features[i] = ComputeKeypoints(f.features[i].View());
    f.k_oracle[i] = ComputeKeypoints(f.oracle[i].View());
    f.features_kp_oracle[i] = f.oracle[i];
    f.k_features_kp_oracle[i] = KeypointsAtCells(f.features_kp_oracle[i], f.k_features[i].cell);
    const std::string dwhat = dataset.DepthPath(tc.traverse, tc.camera, frame).string();
    f.depth_features[i] = KeypointDepths(f.k_features[i], view.depth, {}, dwhat);
    f.depth_oracle[i] = KeypointDepths(f.k_oracle[i], view.depth, {}, dwhat);
    progress.Tick();
  });
  progress.Finish();
  return f;
}

// How many channels' keypoints of query frame qi and reference frame ri lie within
// repeat_radius_m of each other in 3D (cells without a world point never count).
int SameSurfaceKeypoints(const StudyFrames& q, const StudyFrames& r, const FrameKeypoints& kq,
                         const FrameKeypoints& kr, long qi, int ri, double radius) {
  int same = 0;
  for (size_t k = 0; k < kq.cell.size(); ++k) {
    const Eigen::Vector3d& a = q.cell_points[qi][kq.cell[k]];
    const Eigen::Vector3d& b = r.cell_points[ri][kr.cell[k]];
    if (!std::isnan(a.x()) && !std::isnan(b.x())) same += (a - b).norm() <= radius;
  }
  return same;
}

// Mean over queries of the share of channels whose keypoints of query and reference lie
// within repeat_radius_m in 3D: best reference frame near the query, and mean over far frames.
std::pair<double, double> Repeatability(const StudyFrames& q, const StudyFrames& r,
                                        const std::vector<FrameKeypoints>& kq,
                                        const std::vector<FrameKeypoints>& kr,
                                        const GroundTruth& gt, const OracleBoundOptions& o) {
  std::vector<double> best(q.size(), 0), far_sum(q.size(), 0), far_n(q.size(), 0);
  ParallelFor(q.size(), o.threads, [&](long qi) {
    for (int ri = 0; ri < r.size(); ++ri) {
      const double dist = (gt.reference_positions[ri] - gt.query_positions[qi]).norm();
      if (dist > o.near_window_m && dist <= o.far_m) continue;
      const int channels = static_cast<int>(kq[qi].cell.size());
      const int same = SameSurfaceKeypoints(q, r, kq[qi], kr[ri], qi, ri, o.repeat_radius_m);
      const double share = same / static_cast<double>(channels);
      if (dist <= o.near_window_m) {
        best[qi] = std::max(best[qi], share);
      } else {
        far_sum[qi] += share;
        far_n[qi] += 1;
      }
    }
  });
  double b = 0, fs = 0, fn = 0;
  for (int i = 0; i < q.size(); ++i) {
    b += best[i];
    fs += far_sum[i];
    fn += far_n[i];
  }
  return {q.size() ? b / q.size() : 0, fn > 0 ? fs / fn : 0};
}

// The covisible reference frame of each query: within near_window_m, the most channels'
// keypoints within repeat_radius_m of the query's in 3D (the first on ties); -1 when none lies within
// near_window_m.
std::vector<int> CovisibleFrames(const StudyFrames& q, const StudyFrames& r,
                                 const std::vector<FrameKeypoints>& kq,
                                 const std::vector<FrameKeypoints>& kr, const GroundTruth& gt,
                                 const OracleBoundOptions& o) {
  std::vector<int> best(q.size(), -1);
  ParallelFor(q.size(), o.threads, [&](long qi) {
    int most = -1;
    for (int ri = 0; ri < r.size(); ++ri) {
      if ((gt.reference_positions[ri] - gt.query_positions[qi]).norm() > o.near_window_m) continue;
      const int same = SameSurfaceKeypoints(q, r, kq[qi], kr[ri], qi, ri, o.repeat_radius_m);
      if (same > most) {
        most = same;
        best[qi] = ri;
      }
    }
  });
  return best;
}

// Per frame, the L2-normalised descriptor at each channel's keypoint (channels x channels,
// keypoint-major; zero where the cell's descriptor is zero), computed once per frame.
std::vector<std::vector<float>> UnitKeypointDescriptors(const std::vector<DenseTensor>& t,
                                                        const std::vector<FrameKeypoints>& k, int threads) {
  std::vector<std::vector<float>> out(t.size());
  ParallelFor(static_cast<long>(t.size()), threads, [&](long i) {
    const int channels = t[i].channels, n = static_cast<int>(k[i].cell.size());
    out[i].assign(static_cast<size_t>(n) * channels, 0.f);
    for (int j = 0; j < n; ++j) {
      const float* x = t[i].View().Cell(k[i].cell[j]);
      double xx = 0;
      for (int c = 0; c < channels; ++c) xx += static_cast<double>(x[c]) * x[c];
      if (xx <= 0) continue;
      const double inv = 1 / std::sqrt(xx);
      for (int c = 0; c < channels; ++c) out[i][static_cast<size_t>(j) * channels + c] = static_cast<float>(x[c] * inv);
    }
  });
  return out;
}

// Mean over channels of the cosine of the descriptors at channel k's keypoint in two frames.
double KeypointSimilarity(const std::vector<float>& a, const std::vector<float>& b, int keypoints) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += static_cast<double>(a[i]) * b[i];
  return keypoints ? sum / keypoints : 0;
}

OracleBoundQuery::Separation Separate(const std::vector<DenseTensor>& tq, const std::vector<FrameKeypoints>& kq,
                                      const std::vector<DenseTensor>& tr, const std::vector<FrameKeypoints>& kr,
                                      const std::vector<int>& covisible, const GroundTruth& gt, const OracleBoundOptions& o) {
  const int nq = static_cast<int>(tq.size()), nr = static_cast<int>(tr.size());
  const auto uq = UnitKeypointDescriptors(tq, kq, o.threads), ur = UnitKeypointDescriptors(tr, kr, o.threads);
  std::vector<OracleBoundQuery::Separation> per(nq);
  std::vector<char> counted(nq, 0);
  ParallelFor(nq, o.threads, [&](long qi) {
    if (covisible[qi] < 0) return;
    const int keypoints = static_cast<int>(kq[qi].cell.size());
    const double s_cov = KeypointSimilarity(uq[qi], ur[covisible[qi]], keypoints);
    double sum = 0, sum2 = 0, above = 0;
    int n = 0;
    for (int ri = 0; ri < nr; ++ri) {
      if ((gt.reference_positions[ri] - gt.query_positions[qi]).norm() <= o.far_m) continue;
      const double s = KeypointSimilarity(uq[qi], ur[ri], keypoints);
      sum += s;
      sum2 += s * s;
      above += s >= s_cov;
      ++n;
    }
    if (n == 0) return;
    per[qi].covisible = s_cov;
    per[qi].far = sum / n;
    per[qi].far_sd = std::sqrt(std::max(0.0, sum2 / n - per[qi].far * per[qi].far));
    per[qi].far_above_share = above / n;
    counted[qi] = 1;
  });
  OracleBoundQuery::Separation out;
  int n = 0;
  for (int qi = 0; qi < nq; ++qi) {
    if (!counted[qi]) continue;
    out.covisible += per[qi].covisible;
    out.far += per[qi].far;
    out.far_sd += per[qi].far_sd;
    out.far_above_share += per[qi].far_above_share;
    ++n;
  }
  if (n > 0) {
    out.covisible /= n;
    out.far /= n;
    out.far_sd /= n;
    out.far_above_share /= n;
  }
  return out;
}

std::string FormatDepth(double d) { return std::isinf(d) ? "inf" : ShortestDouble(d); }

std::string Fixed3(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

}  // namespace

OracleCode MakeOracleCode(int channels, double sigma_m, unsigned long long seed) {
  if (channels < 1) JANUS_INPUT_ERROR("oracle code: channels must be >= 1, got " << channels);
  if (!(sigma_m > 0) || !std::isfinite(sigma_m))
    JANUS_INPUT_ERROR("oracle code: sigma_m must be finite and > 0, got " << sigma_m);
  Rng rng(DeriveSeed(seed, "oracle-code"));
  OracleCode code;
  code.frequency.resize(channels);
  code.phase.resize(channels);
  for (int k = 0; k < channels; ++k) {
    for (int j = 0; j < 3; ++j) code.frequency[k][j] = rng.Normal(0, 1.0 / sigma_m);
    code.phase[k] = rng.Uniform(0, 2 * M_PI);
  }
  return code;
}

DenseTensor OracleTensor(const CovisibilityView& view, int rows, int cols, const OracleCode& code,
                         double max_depth_m, std::vector<Eigen::Vector3d>* cell_points) {
  CheckCovisibilityView(view, "oracle tensor", "the view");
  const int width = view.camera.width, height = view.camera.height;
  if (rows < 1 || cols < 1 || rows > height || cols > width)
    JANUS_INPUT_ERROR("oracle tensor: a " << rows << "x" << cols << " grid on a " << width << "x"
                      << height << " image: need 1 <= rows <= height and 1 <= cols <= width");
  DenseTensor t;
  t.rows = rows;
  t.cols = cols;
  t.channels = code.channels();
  t.stride = std::max(1, width / cols);
  t.data.assign(static_cast<size_t>(t.rows) * t.cols * t.channels, 0.f);
  if (cell_points) cell_points->assign(static_cast<size_t>(t.rows) * t.cols, Eigen::Vector3d::Constant(NAN));
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      const int px = static_cast<int>((c + 0.5) * width / cols);
      const int py = static_cast<int>((r + 0.5) * height / rows);
      const float z = view.depth.at<float>(py, px);
      if (!std::isfinite(z) || z < 0)
        JANUS_INPUT_ERROR("oracle tensor: depth " << z << " at pixel (" << px << ", " << py
                          << "): must be finite and >= 0");
      if (!(z > 0) || z > max_depth_m) continue;
      const Eigen::Vector3d x =
          view.world_from_camera * view.camera.Backproject(Eigen::Vector2d(px + 0.5, py + 0.5), z);
      if (cell_points) (*cell_points)[static_cast<size_t>(r) * t.cols + c] = x;
      float* out = &t.data[(static_cast<size_t>(r) * t.cols + c) * t.channels];
      for (int k = 0; k < t.channels; ++k)
        out[k] = static_cast<float>(std::cos(code.frequency[k].dot(x) + code.phase[k]));
    }
  }
  return t;
}

void OracleBoundOptions::Check() const {
  auto positive = [](double v, const char* key) {
    if (!(v > 0) || !std::isfinite(v))
      JANUS_INPUT_ERROR("oracle bound: " << key << " must be finite and > 0, got " << v);
  };
  positive(sigma_m, "sigma_m");
  positive(max_depth_m, "max_depth_m");
  positive(radius_m, "radius_m");
  positive(repeat_radius_m, "repeat_radius_m");
  positive(near_window_m, "near_window_m");
  if (!(far_m > near_window_m) || !std::isfinite(far_m))
    JANUS_INPUT_ERROR("oracle bound: far_m must be finite and > near_window_m (" << near_window_m << "), got " << far_m);
  if (top_n < 1) JANUS_INPUT_ERROR("oracle bound: top_n must be >= 1, got " << top_n);
  GridSpec grid{depth_thresholds_m, seq_lens, {1}};
  grid.Check();
  if (threads < 0) JANUS_INPUT_ERROR("oracle bound: threads must be >= 0, got " << threads);
}

OracleBoundResult RunOracleBound(const Dataset& dataset, const TraverseCamera& reference,
                                 const std::vector<TraverseCamera>& queries,
                                 const OracleBoundOptions& options) {
  options.Check();
  if (queries.empty()) JANUS_INPUT_ERROR("oracle bound: no query traverse given");
  LearnedFeatureOptions lo;
  lo.model = options.model;
  const auto model = LearnedModel::Load(lo.ResolvedModel());
  const OracleCode code = MakeOracleCode(model->info().channels, options.sigma_m, options.seed);
  OracleBoundResult result;
  result.reference = reference.traverse + "/" + reference.camera;
  const StudyFrames ref = LoadFrames(dataset, reference, *model, code, options, false);
  const int nr = ref.size();
  GridSpec grid{options.depth_thresholds_m, options.seq_lens, {1}, options.sequence_anchor};
  const int max_l = *std::max_element(options.seq_lens.begin(), options.seq_lens.end());
  for (const TraverseCamera& tc : queries) {
    const bool exchange = model->GlobalFromImage() &&
                          CamerasLookOpposite(dataset, reference.traverse, reference.camera,
                                              dataset, tc.traverse, tc.camera);
    const StudyFrames q = LoadFrames(dataset, tc, *model, code, options, exchange);
    const GroundTruth gt = GroundTruthFromDataset(dataset, reference.traverse, tc.traverse);
    if (gt.num_queries() != q.size() || static_cast<int>(gt.reference_positions.size()) != nr)
      JANUS_INPUT_ERROR(dataset.root().string() << ": poses of " << tc.traverse << " or "
                        << reference.traverse << " do not cover their frames");
    OracleBoundQuery qs;
    qs.query = tc.traverse + "/" + tc.camera;
    qs.num_queries = q.size();
    qs.chance = ChanceRecallAtRadius(gt, nr, options.radius_m);
    // Global top-N of the model's head (ties: lower reference index).
    std::vector<std::vector<int>> top(q.size()), all(q.size());
    const int n_top = std::min(options.top_n, nr);
    for (int qi = 0; qi < q.size(); ++qi) {
      std::vector<std::pair<double, int>> s(nr);
      for (int ri = 0; ri < nr; ++ri) {
        double dot = 0;
        for (size_t k = 0; k < q.global[qi].size(); ++k) dot += q.global[qi][k] * ref.global[ri][k];
        s[ri] = {-dot, ri};
      }
      std::stable_sort(s.begin(), s.end());
      bool any = false;
      for (int j = 0; j < n_top; ++j) {
        top[qi].push_back(s[j].second);
        any = any || gt.IsCorrect(qi, s[j].second, options.radius_m);
      }
      qs.global_top1_recall += gt.IsCorrect(qi, top[qi][0], options.radius_m);
      qs.global_top_n_recall += any;
      all[qi].resize(nr);
      for (int ri = 0; ri < nr; ++ri) all[qi][ri] = ri;
    }
    qs.global_top1_recall /= std::max(1, q.size());
    qs.global_top_n_recall /= std::max(1, q.size());
    std::tie(qs.features_keypoint_repeatability, qs.features_keypoint_repeatability_far) =
        Repeatability(q, ref, q.k_features, ref.k_features, gt, options);
    std::tie(qs.oracle_keypoint_repeatability, qs.oracle_keypoint_repeatability_far) =
        Repeatability(q, ref, q.k_oracle, ref.k_oracle, gt, options);
    const std::vector<int> covisible =
        CovisibleFrames(q, ref, q.k_features, ref.k_features, gt, options);
    qs.features_separation = Separate(q.features, q.k_features, ref.features, ref.k_features, covisible, gt, options);
    qs.features_keypoints_separation = Separate(q.features_kp_oracle, q.k_features_kp_oracle, ref.features_kp_oracle,
                                                ref.k_features_kp_oracle, covisible, gt, options);
    const std::vector<int> covisible_oracle =
        CovisibleFrames(q, ref, q.k_oracle, ref.k_oracle, gt, options);
    qs.oracle_separation = Separate(q.oracle, q.k_oracle, ref.oracle, ref.k_oracle, covisible_oracle, gt, options);
    result.queries.push_back(qs);

    const char* tensor_names[] = {"features", "features_keypoints", "oracle"};
    for (int variant = 0; variant < 3; ++variant) {
      const auto& tr = variant == 0 ? ref.features : variant == 1 ? ref.features_kp_oracle : ref.oracle;
      const auto& tq = variant == 0 ? q.features : variant == 1 ? q.features_kp_oracle : q.oracle;
      MatchTraverse mr, mq;
      mr.name = result.reference;
      mq.name = qs.query;
      for (const auto& t : tr) mr.tensors.push_back(t.View());
      for (const auto& t : tq) mq.tensors.push_back(t.View());
      mr.keypoints = variant == 0 ? ref.k_features : variant == 1 ? ref.k_features_kp_oracle : ref.k_oracle;
      mq.keypoints = variant == 0 ? q.k_features : variant == 1 ? q.k_features_kp_oracle : q.k_oracle;
      mr.keypoint_depth_m = variant == 2 ? ref.depth_oracle : ref.depth_features;
      const KeypointDepthTable depth = FlattenDepths(mr);
      for (int set = 0; set < 2; ++set) {
        const auto& candidates = set == 0 ? top : all;
        std::vector<QueryDistances> dist(q.size());
        const WindowSpec windows{max_l, {1}, options.sequence_anchor};
        ParallelFor(q.size(), options.threads, [&](long qi) {
          dist[qi] = ComputeDistances(mr, mq, static_cast<int>(qi), candidates[qi], windows);
        });
        const GridResult g = EvaluateGrid(dist, depth, nr, grid, options.threads);
        for (size_t id = 0; id < grid.depth_thresholds_m.size(); ++id) {
          for (size_t il = 0; il < grid.seq_lens.size(); ++il) {
            const auto& decisions = g.At(static_cast<int>(id), static_cast<int>(il), 0);
            double correct = 0;
            for (int qi = 0; qi < q.size(); ++qi)
              correct += gt.IsCorrect(qi, decisions[qi].match, options.radius_m);
            OracleBoundCell cell;
            cell.query = qs.query;
            cell.tensor = tensor_names[variant];
            cell.candidates = set == 0 ? "global_top_n" : "all";
            cell.depth_threshold_m = grid.depth_thresholds_m[id];
            cell.seq_len = grid.seq_lens[il];
            cell.recall = correct / std::max(1, q.size());
            result.cells.push_back(cell);
          }
        }
      }
    }
  }
  return result;
}

void WriteOracleBound(const std::filesystem::path& folder, const OracleBoundResult& result,
                      const OracleBoundOptions& options) {
  std::filesystem::create_directories(folder);
  const std::string r = ShortestDouble(options.radius_m);
  std::map<std::string, double> chance;
  for (const auto& q : result.queries) chance[q.query] = q.chance;
  std::ostringstream cells;
  cells << "reference,query,tensor,candidates,top_n,depth_threshold_m,seq_len,sequence_anchor,"
        << "seq2single_recall_at_" << r << "m,chance_recall_at_" << r << "m\n";
  for (const auto& c : result.cells) {
    cells << result.reference << "," << c.query << "," << c.tensor << "," << c.candidates << ","
          << (c.candidates == "all" ? std::string("all") : std::to_string(options.top_n)) << ","
          << FormatDepth(c.depth_threshold_m) << "," << c.seq_len << ","
          << SequenceAnchorName(options.sequence_anchor) << ","
          << ShortestDouble(c.recall) << "," << ShortestDouble(chance[c.query]) << "\n";
  }
  WriteFileAtomic(folder / "cells.csv", cells.str());
  std::ostringstream qs;
  qs << "reference,query,num_queries,chance_recall_at_" << r << "m,global_top1_recall_at_" << r
     << "m,global_top" << options.top_n << "_any_within_" << r << "m,"
     << "features_keypoints_same_surface_share_near,features_keypoints_same_surface_share_far,"
     << "oracle_keypoints_same_surface_share_near,oracle_keypoints_same_surface_share_far";
  for (const char* t : {"features", "features_keypoints", "oracle"})
    qs << "," << t << "_keypoint_cosine_covisible," << t << "_keypoint_cosine_far," << t
       << "_keypoint_cosine_far_sd," << t << "_far_frames_at_or_above_covisible_share";
  qs << "\n";
  for (const auto& q : result.queries) {
    qs << result.reference << "," << q.query << "," << q.num_queries << "," << ShortestDouble(q.chance)
       << "," << ShortestDouble(q.global_top1_recall) << "," << ShortestDouble(q.global_top_n_recall)
       << "," << ShortestDouble(q.features_keypoint_repeatability) << ","
       << ShortestDouble(q.features_keypoint_repeatability_far) << ","
       << ShortestDouble(q.oracle_keypoint_repeatability) << ","
       << ShortestDouble(q.oracle_keypoint_repeatability_far);
    for (const auto* sep : {&q.features_separation, &q.features_keypoints_separation, &q.oracle_separation})
      qs << "," << ShortestDouble(sep->covisible) << "," << ShortestDouble(sep->far) << ","
         << ShortestDouble(sep->far_sd) << "," << ShortestDouble(sep->far_above_share);
    qs << "\n";
  }
  WriteFileAtomic(folder / "queries.csv", qs.str());
}

std::string OracleBoundSummary(const OracleBoundResult& result, const OracleBoundOptions& options) {
  std::ostringstream s;
  s << "reference " << result.reference << "; seq2single recall@" << ShortestDouble(options.radius_m)
    << " m, best cell (d, l) of each tensor; candidates: global top-" << options.top_n << " | all\n";
  for (const auto& q : result.queries) {
    s << q.query << " (" << q.num_queries << " queries): chance " << Fixed3(q.chance)
      << ", global top-1 " << Fixed3(q.global_top1_recall) << ", some top-"
      << options.top_n << " " << Fixed3(q.global_top_n_recall) << "\n";
    const OracleBoundQuery::Separation* separation[] = {&q.features_separation, &q.features_keypoints_separation,
                                                        &q.oracle_separation};
    int variant = 0;
    for (const char* tensor : {"features", "features_keypoints", "oracle"}) {
      const OracleBoundQuery::Separation& sep = *separation[variant++];
      s << "  " << tensor << ":";
      for (const char* set : {"global_top_n", "all"}) {
        const OracleBoundCell* best = nullptr;
        for (const auto& c : result.cells)
          if (c.query == q.query && c.tensor == tensor && c.candidates == set &&
              (!best || c.recall > best->recall))
            best = &c;
        if (best)
          s << "  " << Fixed3(best->recall) << " (d=" << FormatDepth(best->depth_threshold_m)
            << ", l=" << best->seq_len << ")";
      }
      s << "; keypoint cosine covisible " << Fixed3(sep.covisible) << ", far " << Fixed3(sep.far) << " (sd "
        << Fixed3(sep.far_sd) << "), far frames at or above it " << Fixed3(sep.far_above_share) << "\n";
    }
  }
  return s.str();
}

}  // namespace janus
