#include "analysis/depth_quality/depth_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <ceres/ceres.h>

#include "core/error.h"

namespace janus {
namespace {

// (scale * p + shift - g) / g, with its analytic Jacobian (p / g, 1 / g): one of these per
// pixel, so the evaluation cost of each one is the cost of the fit.
class RelativeAlignmentCost : public ceres::SizedCostFunction<1, 1, 1> {
 public:
  RelativeAlignmentCost(double pred, double gt) : pred_(pred), gt_(gt) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = (parameters[0][0] * pred_ + parameters[1][0] - gt_) / gt_;
    if (jacobians != nullptr) {
      if (jacobians[0] != nullptr) jacobians[0][0] = pred_ / gt_;
      if (jacobians[1] != nullptr) jacobians[1][0] = 1.0 / gt_;
    }
    return true;
  }

 private:
  double pred_, gt_;
};

// Lower bound of the estimated Cauchy scale (relative error), so that exact data does
// not drive the loss scale to 0.
constexpr double kMinCauchyScale = 1e-4;

double Median(std::vector<double> v) {
  JANUS_CHECK(!v.empty());
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

void MetricsCells(std::ostringstream& s, const DepthMetrics& m) {
  s << m.gt_pixels << "," << m.count << "," << Num(m.coverage) << "," << Num(m.abs_rel) << ","
    << Num(m.sq_rel) << "," << Num(m.rmse) << "," << Num(m.rmse_log) << "," << Num(m.delta1)
    << "," << Num(m.delta2) << "," << Num(m.delta3);
}

}  // namespace

void DepthMetricAccumulator::Add(double gt, double pred) {
  ++gt_pixels;
  if (!(pred > 0) || !std::isfinite(pred)) return;
  ++count;
  const double d = pred - gt;
  abs_rel += std::abs(d) / gt;
  sq_rel += d * d / gt;
  sq += d * d;
  const double l = std::log(pred) - std::log(gt);
  sq_log += l * l;
  const double ratio = std::max(pred / gt, gt / pred);
  if (ratio < 1.25) ++delta[0];
  if (ratio < 1.25 * 1.25) ++delta[1];
  if (ratio < 1.25 * 1.25 * 1.25) ++delta[2];
}

void DepthMetricAccumulator::Merge(const DepthMetricAccumulator& o) {
  gt_pixels += o.gt_pixels;
  count += o.count;
  abs_rel += o.abs_rel;
  sq_rel += o.sq_rel;
  sq += o.sq;
  sq_log += o.sq_log;
  for (int i = 0; i < 3; ++i) delta[i] += o.delta[i];
}

DepthMetrics DepthMetrics::From(const DepthMetricAccumulator& a) {
  DepthMetrics m;
  m.gt_pixels = a.gt_pixels;
  m.count = a.count;
  m.coverage = a.gt_pixels > 0 ? static_cast<double>(a.count) / a.gt_pixels : 0.0;
  if (a.count == 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    m.abs_rel = m.sq_rel = m.rmse = m.rmse_log = m.delta1 = m.delta2 = m.delta3 = nan;
    return m;
  }
  const double n = static_cast<double>(a.count);
  m.abs_rel = a.abs_rel / n;
  m.sq_rel = a.sq_rel / n;
  m.rmse = std::sqrt(a.sq / n);
  m.rmse_log = std::sqrt(a.sq_log / n);
  m.delta1 = a.delta[0] / n;
  m.delta2 = a.delta[1] / n;
  m.delta3 = a.delta[2] / n;
  return m;
}

void DepthAlignmentOptions::Check() const {
  JANUS_CHECK_OPTION(DepthAlignmentOptions, cauchy_scale,
                     std::isfinite(cauchy_scale) && cauchy_scale >= 0);
  JANUS_CHECK_OPTION(DepthAlignmentOptions, max_points, max_points >= 2);
  JANUS_CHECK_OPTION(DepthAlignmentOptions, max_iterations, max_iterations >= 1);
}

DepthAlignment AlignDepth(const cv::Mat& pred, const cv::Mat& gt,
                          const DepthAlignmentOptions& options) {
  options.Check();
  JANUS_CHECK(pred.type() == CV_32FC1 && gt.type() == CV_32FC1 && pred.size() == gt.size());
  std::vector<double> p, g;
  for (int r = 0; r < gt.rows; ++r) {
    const float* gr = gt.ptr<float>(r);
    const float* pr = pred.ptr<float>(r);
    for (int c = 0; c < gt.cols; ++c)
      if (gr[c] > 0 && pr[c] > 0) {
        p.push_back(pr[c]);
        g.push_back(gr[c]);
      }
  }
  DepthAlignment a;
  if (p.size() > static_cast<size_t>(options.max_points)) {
    const size_t stride = (p.size() + options.max_points - 1) / options.max_points;
    size_t k = 0;
    for (size_t i = 0; i < p.size(); i += stride, ++k) {
      p[k] = p[i];
      g[k] = g[i];
    }
    p.resize(k);
    g.resize(k);
  }
  a.num_points = static_cast<int>(p.size());
  if (p.size() < 2) return a;

  double scale = Median(g) / Median(p), shift = 0;
  // One problem for every round: only the loss scale changes (shared by all residuals).
  ceres::LossFunctionWrapper loss(nullptr, ceres::TAKE_OWNERSHIP);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (size_t i = 0; i < p.size(); ++i)
    problem.AddResidualBlock(new RelativeAlignmentCost(p[i], g[i]), &loss, &scale, &shift);
  auto solve = [&](double cauchy_scale, ceres::Solver::Summary* summary) {
    loss.Reset(new ceres::CauchyLoss(cauchy_scale), ceres::TAKE_OWNERSHIP);
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    solver.max_num_iterations = options.max_iterations;
    solver.num_threads = 1;  // Deterministic and cheap: two parameters.
    solver.function_tolerance = 1e-12;
    solver.gradient_tolerance = 1e-14;
    solver.parameter_tolerance = 1e-12;
    solver.logging_type = ceres::SILENT;
    ceres::Solve(solver, &problem, summary);
  };
  ceres::Solver::Summary summary;
  if (options.cauchy_scale > 0) {
    solve(options.cauchy_scale, &summary);
    a.cauchy_scale = options.cauchy_scale;
  } else {
    // Cauchy M-estimation with an estimated residual scale: start at 0.1, then set the
    // loss scale to 2.385 sigma (95 % efficiency for Gaussian inliers) with sigma =
    // 1.4826 MAD of the current residuals, until it settles (at most 5 rounds).
    double cauchy = 0.1;
    for (int round = 0; round < 5; ++round) {
      solve(cauchy, &summary);
      a.cauchy_scale = cauchy;
      std::vector<double> abs_r(p.size());
      for (size_t i = 0; i < p.size(); ++i) abs_r[i] = std::abs((scale * p[i] + shift - g[i]) / g[i]);
      const double next = std::max(kMinCauchyScale, 2.385 * 1.4826 * Median(abs_r));
      const bool settled = std::abs(next - cauchy) <= 0.05 * cauchy;
      cauchy = next;
      if (settled) break;
    }
  }
  a.scale = scale;
  a.shift = shift;
  a.converged = summary.termination_type == ceres::CONVERGENCE;
  a.solver_report = summary.BriefReport();
  return a;
}

void DepthQualityOptions::Check() const {
  auto fail = [&](const std::string& constraint) {
    std::string v = "[";
    for (size_t i = 0; i < band_edges_m.size(); ++i) v += (i ? ", " : "") + Num(band_edges_m[i]);
    throw OptionViolation("DepthQualityOptions", "band_edges_m", v + "]", constraint);
  };
  if (band_edges_m.empty()) fail("!band_edges_m.empty()");
  for (size_t i = 0; i < band_edges_m.size(); ++i) {
    if (!(std::isfinite(band_edges_m[i]) && band_edges_m[i] >= 0)) fail("every edge finite and >= 0");
    if (i > 0 && !(band_edges_m[i] > band_edges_m[i - 1])) fail("edges strictly increasing");
  }
  JANUS_CHECK_OPTION(DepthQualityOptions, min_gt_depth_m, min_gt_depth_m > 0);
  JANUS_CHECK_OPTION(DepthQualityOptions, max_gt_depth_m,
                     max_gt_depth_m == 0 || max_gt_depth_m > min_gt_depth_m);
  alignment.Check();
}

std::string DepthQualityOptions::BandName(int band) const {
  JANUS_CHECK(band >= 0 && band < NumBands());
  if (band + 1 == NumBands()) return Num(band_edges_m[band]) + "+";
  return Num(band_edges_m[band]) + "-" + Num(band_edges_m[band + 1]);
}

int DepthQualityOptions::BandOf(double depth_m) const {
  int band = -1;
  for (int i = 0; i < NumBands(); ++i)
    if (depth_m >= band_edges_m[i]) band = i;
  return band;
}

DepthQuality::DepthQuality(const DepthQualityOptions& options) : options_(options) {
  options_.Check();
  raw_band.resize(options_.NumBands());
  aligned_band.resize(options_.NumBands());
}

DepthFrameQuality EvaluateDepthFrame(const DepthQualityOptions& options, int frame,
                                     const cv::Mat& pred, const cv::Mat& gt) {
  JANUS_CHECK(pred.type() == CV_32FC1 && gt.type() == CV_32FC1);
  JANUS_CHECK_MSG(pred.size() == gt.size(), "prediction " << pred.cols << "x" << pred.rows
                                                          << " vs gt " << gt.cols << "x" << gt.rows);
  // Gt outside [min, max] is no depth for every metric and for the fit.
  cv::Mat g = gt.clone();
  for (int r = 0; r < g.rows; ++r) {
    float* row = g.ptr<float>(r);
    for (int c = 0; c < g.cols; ++c)
      if (row[c] < options.min_gt_depth_m ||
          (options.max_gt_depth_m > 0 && row[c] > options.max_gt_depth_m))
        row[c] = 0;
  }
  DepthFrameQuality f;
  f.frame = frame;
  f.alignment = AlignDepth(pred, g, options.alignment);
  f.raw_band.resize(options.NumBands());
  f.aligned_band.resize(options.NumBands());
  for (int r = 0; r < g.rows; ++r) {
    const float* gr = g.ptr<float>(r);
    const float* pr = pred.ptr<float>(r);
    for (int c = 0; c < g.cols; ++c) {
      if (gr[c] <= 0) continue;
      const double p = pr[c];
      const double pa = p > 0 ? f.alignment.scale * p + f.alignment.shift : 0.0;
      f.raw_all.Add(gr[c], p);
      f.aligned_all.Add(gr[c], pa);
      const int band = options.BandOf(gr[c]);
      if (band >= 0) {
        f.raw_band[band].Add(gr[c], p);
        f.aligned_band[band].Add(gr[c], pa);
      }
    }
  }
  return f;
}

void DepthQuality::Add(const DepthFrameQuality& f) {
  JANUS_CHECK(static_cast<int>(f.raw_band.size()) == options_.NumBands());
  raw_all.Merge(f.raw_all);
  aligned_all.Merge(f.aligned_all);
  for (int b = 0; b < options_.NumBands(); ++b) {
    raw_band[b].Merge(f.raw_band[b]);
    aligned_band[b].Merge(f.aligned_band[b]);
  }
  Frame fr;
  fr.frame = f.frame;
  fr.alignment = f.alignment;
  fr.raw = DepthMetrics::From(f.raw_all);
  fr.aligned = DepthMetrics::From(f.aligned_all);
  frames.push_back(fr);
}

void DepthQuality::AddFrame(int frame, const cv::Mat& pred, const cv::Mat& gt) {
  Add(EvaluateDepthFrame(options_, frame, pred, gt));
}

std::string DepthQuality::SummaryCsv(const std::string& traverse, const std::string& camera,
                                     const std::string& source) const {
  std::ostringstream s;
  s << "traverse,camera,source,alignment,band,frames,gt_pixels,count,coverage,abs_rel,sq_rel,"
       "rmse,rmse_log,delta1,delta2,delta3\n";
  auto row = [&](const char* alignment, const std::string& band, const DepthMetricAccumulator& a) {
    s << traverse << "," << camera << "," << source << "," << alignment << "," << band << ","
      << frames.size() << ",";
    MetricsCells(s, DepthMetrics::From(a));
    s << "\n";
  };
  row("raw", "all", raw_all);
  for (int b = 0; b < options_.NumBands(); ++b) row("raw", options_.BandName(b), raw_band[b]);
  row("aligned", "all", aligned_all);
  for (int b = 0; b < options_.NumBands(); ++b)
    row("aligned", options_.BandName(b), aligned_band[b]);
  return s.str();
}

std::string DepthQuality::FramesCsv(const std::string& traverse,
                                    const std::string& camera) const {
  std::ostringstream s;
  s << "traverse,camera,frame,scale,shift,fit_points,converged,raw_coverage,raw_abs_rel,raw_rmse,raw_delta1,"
       "aligned_abs_rel,aligned_rmse,aligned_delta1\n";
  for (const auto& f : frames)
    s << traverse << "," << camera << "," << f.frame << "," << Num(f.alignment.scale) << "," << Num(f.alignment.shift) << ","
      << f.alignment.num_points << "," << (f.alignment.converged ? 1 : 0) << ","
      << Num(f.raw.coverage) << "," << Num(f.raw.abs_rel) << "," << Num(f.raw.rmse) << ","
      << Num(f.raw.delta1) << "," << Num(f.aligned.abs_rel) << "," << Num(f.aligned.rmse) << ","
      << Num(f.aligned.delta1) << "\n";
  return s.str();
}

}  // namespace janus
