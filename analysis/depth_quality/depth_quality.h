// Depth quality against ground truth: the standard single-view depth metrics (Eigen et
// al., NIPS 2014) raw and after a robust scale-and-shift alignment, overall and per depth
// band (docs/method.md, "Depth sources and baselines").
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace janus {

// Sums over the pixels where both gt and the prediction have depth.
struct DepthMetricAccumulator {
  long gt_pixels = 0;     // Pixels with gt depth (in the band).
  long count = 0;         // Of those, pixels with a predicted depth.
  double abs_rel = 0;     // Sum |p - g| / g
  double sq_rel = 0;      // Sum (p - g)^2 / g
  double sq = 0;          // Sum (p - g)^2
  double sq_log = 0;      // Sum (log p - log g)^2
  long delta[3] = {0, 0, 0};  // Pixels with max(p/g, g/p) < 1.25^(i+1)

  void Add(double gt, double pred);  // gt > 0; pred <= 0 counts as missing.
  void Merge(const DepthMetricAccumulator& other);
};

// Means over the counted pixels. Pixels without a prediction are not in the means;
// `coverage` reports them (so a sparse estimator cannot look good by predicting little).
struct DepthMetrics {
  long gt_pixels = 0;   // Pixels with gt depth.
  long count = 0;       // Pixels with gt and predicted depth.
  double coverage = 0;  // count / gt_pixels (0 when gt_pixels = 0).
  double abs_rel = 0, sq_rel = 0, rmse = 0, rmse_log = 0;
  double delta1 = 0, delta2 = 0, delta3 = 0;  // Fractions of count: delta < 1.25, 1.25^2, 1.25^3.

  static DepthMetrics From(const DepthMetricAccumulator& acc);
};

// pred_aligned = scale * pred + shift, fitted robustly.
struct DepthAlignment {
  double scale = 1;
  double shift = 0;         // Metres.
  int num_points = 0;       // Pixels used in the fit.
  bool converged = false;   // Ceres reported convergence.
  double cauchy_scale = 0;  // Loss scale of the final fit.
  std::string solver_report;  // Ceres Solver::Summary::BriefReport().
};

struct DepthAlignmentOptions {
  // Residual (scale * p + shift - g) / g under a Cauchy loss of this scale: relative
  // errors well above it (outliers) have a bounded influence. 0 = estimated from the
  // data (2.385 x 1.4826 x the median absolute residual, re-fitted until it settles).
  double cauchy_scale = 0;
  int max_points = 20000;  // At most this many pixels, taken on a regular stride (deterministic).
  int max_iterations = 100;  // Ceres iterations.

  void Check() const;
};

// Fits scale and shift so that scale * pred + shift ~ gt over the pixels where both have
// depth, starting from median scaling. Fewer than 2 pixels: identity, num_points as found.
DepthAlignment AlignDepth(const cv::Mat& pred, const cv::Mat& gt,
                          const DepthAlignmentOptions& options);

struct DepthQualityOptions {
  // Band edges in metres: bands [e0, e1), [e1, e2), ..., [e_last, inf).
  std::vector<double> band_edges_m = {0, 10, 20, 40};
  double min_gt_depth_m = 1e-3;  // Gt below this is treated as no depth.
  double max_gt_depth_m = 0;     // Gt above this is ignored (0 = no cap).
  DepthAlignmentOptions alignment;  // Alignment is fitted per frame.

  void Check() const;
  int NumBands() const { return static_cast<int>(band_edges_m.size()); }
  // "0-10", "10-20", "20-40", "40+"
  std::string BandName(int band) const;
  // The band of a depth, or -1 below the first edge.
  int BandOf(double depth_m) const;
};

// The metrics of one frame: its alignment and its accumulators (merged by DepthQuality).
struct DepthFrameQuality {
  int frame = 0;
  DepthAlignment alignment;
  DepthMetricAccumulator raw_all, aligned_all;
  std::vector<DepthMetricAccumulator> raw_band, aligned_band;  // One per band.
};

// Evaluates one frame (pred and gt CV_32FC1 metres of equal size, 0 = no depth); pure, so
// frames may be evaluated in parallel and merged in frame order.
DepthFrameQuality EvaluateDepthFrame(const DepthQualityOptions& options, int frame,
                                     const cv::Mat& pred, const cv::Mat& gt);

// Accumulated metrics of one (traverse, camera, source): all pixels and per band, raw
// and aligned (pooled over all pixels of all frames), plus the per-frame alignments.
struct DepthQuality {
  DepthMetricAccumulator raw_all, aligned_all;
  std::vector<DepthMetricAccumulator> raw_band, aligned_band;  // One per band.
  struct Frame {
    int frame = 0;
    DepthAlignment alignment;
    DepthMetrics raw, aligned;
  };
  std::vector<Frame> frames;  // In the order added.

  explicit DepthQuality(const DepthQualityOptions& options);
  // Merges one frame's result.
  void Add(const DepthFrameQuality& frame);
  // Add(EvaluateDepthFrame(options, frame, pred, gt)).
  void AddFrame(int frame, const cv::Mat& pred, const cv::Mat& gt);

  // The summary table: header and one row per (alignment, band) with "all" first.
  std::string SummaryCsv(const std::string& traverse, const std::string& camera,
                         const std::string& source) const;
  // Header and one row per frame: traverse, camera, frame, scale, shift, raw and aligned
  // abs_rel/rmse/delta1, coverage.
  std::string FramesCsv(const std::string& traverse, const std::string& camera) const;

 private:
  DepthQualityOptions options_;
};

}  // namespace janus
