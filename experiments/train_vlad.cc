#include "experiments/train_vlad.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "core/dataset.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"
#include "core/rng.h"
#include "experiments/train_whitening.h"
#include "matcher/learned_model.h"
#include "matcher/parallel.h"
#include "matcher/torch_model_file.h"

namespace janus::experiments {

void SphericalKMeansOptions::Check() const {
  JANUS_CHECK_OPTION(SphericalKMeansOptions, clusters, clusters >= 1 && clusters <= 256);
  JANUS_CHECK_OPTION(SphericalKMeansOptions, iterations, iterations >= 1 && iterations <= 1000);
  JANUS_CHECK_OPTION(SphericalKMeansOptions, restarts, restarts >= 1 && restarts <= 100);
}

namespace {

double Dot(const float* a, const float* b, int n) {
  double d = 0;
  for (int k = 0; k < n; ++k) d += static_cast<double>(a[k]) * b[k];
  return d;
}

}  // namespace

SphericalKMeans FitSphericalKMeans(const std::vector<float>& points, int dims, const SphericalKMeansOptions& options,
                                   int threads) {
  options.Check();
  if (dims < 1 || points.size() % dims != 0)
    JANUS_INPUT_ERROR("k-means: " << points.size() << " values for points of " << dims
                                  << " dims. Violated constraint: whole points");
  const long n = static_cast<long>(points.size() / dims);
  const int K = options.clusters;
  if (n < K)
    JANUS_INPUT_ERROR("k-means: " << n << " points for " << K << " clusters. Violated constraint: at least as many "
                                  << "points as clusters");
  for (long i = 0; i < n; ++i) {
    const double norm = std::sqrt(Dot(&points[i * dims], &points[i * dims], dims));
    if (!(std::abs(norm - 1) <= 1e-3))
      JANUS_INPUT_ERROR("k-means: point " << i << " has length " << norm << ". Violated constraint: unit points");
  }
  SphericalKMeans best;
  best.mean_cosine = -2;
  std::vector<int> label(n);
  std::vector<double> cosine(n);
  for (int restart = 0; restart < options.restarts; ++restart) {
    Rng rng(DeriveSeed(options.seed, "kmeans restart " + std::to_string(restart)));
    // K distinct points as the first centres (a partial Fisher-Yates shuffle).
    std::vector<long> order(n);
    for (long i = 0; i < n; ++i) order[i] = i;
    std::vector<float> centres(static_cast<size_t>(K) * dims);
    for (int j = 0; j < K; ++j) {
      const long pick = j + static_cast<long>(rng.Uniform() * static_cast<double>(n - j));
      std::swap(order[j], order[std::min(pick, n - 1)]);
      std::copy_n(&points[order[j] * dims], dims, &centres[static_cast<size_t>(j) * dims]);
    }
    auto assign = [&] {
      ParallelFor(n, threads, [&](long i) {
        int arg = 0;
        double top = -2;
        for (int j = 0; j < K; ++j) {
          const double d = Dot(&points[i * dims], &centres[static_cast<size_t>(j) * dims], dims);
          if (d > top) top = d, arg = j;
        }
        label[i] = arg;
        cosine[i] = top;
      });
    };
    for (int it = 0; it < options.iterations; ++it) {
      assign();
      std::vector<double> sum(static_cast<size_t>(K) * dims, 0.0);
      for (long i = 0; i < n; ++i) {
        double* s = &sum[static_cast<size_t>(label[i]) * dims];
        for (int k = 0; k < dims; ++k) s[k] += points[i * dims + k];
      }
      for (int j = 0; j < K; ++j) {
        double* s = &sum[static_cast<size_t>(j) * dims];
        double ss = 0;
        for (int k = 0; k < dims; ++k) ss += s[k] * s[k];
        if (ss == 0) continue;  // Empty: the centre stays where it was.
        const double norm = std::sqrt(ss);
        for (int k = 0; k < dims; ++k) centres[static_cast<size_t>(j) * dims + k] = static_cast<float>(s[k] / norm);
      }
    }
    assign();
    double mean = 0;
    for (long i = 0; i < n; ++i) mean += cosine[i];
    mean /= static_cast<double>(n);
    if (mean > best.mean_cosine) {
      best.mean_cosine = mean;
      best.centres = centres;
    }
  }
  return best;
}

void TrainVladOptions::Check() const {
  kmeans.Check();
  JANUS_CHECK_OPTION(TrainVladOptions, datasets, !datasets.empty());
  JANUS_CHECK_OPTION(TrainVladOptions, cameras, !cameras.empty());
  JANUS_CHECK_OPTION(TrainVladOptions, samples, samples >= kmeans.clusters && samples <= 1000000);
  JANUS_CHECK_OPTION(TrainVladOptions, temperature, temperature > 0 && temperature <= 1000);
  JANUS_CHECK_OPTION(TrainVladOptions, scale, scale > 0 && scale <= 10);
  JANUS_CHECK_OPTION(TrainVladOptions, dark_scale, dark_scale >= 0 && dark_scale <= 10);
  JANUS_CHECK_OPTION(TrainVladOptions, threads, threads >= 0 && threads <= 1024);
  for (const std::string& c : cameras) TraverseCamera(c, "janus train vlad --camera");
}

TrainVladSummary TrainVlad(const TrainVladOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const int threads = ResolveThreads(options.threads);
  std::unique_ptr<LearnedModel> model = LearnedModel::Load(options.model);
  const LearnedModelInfo& info = model->info();
  if (info.global_head != "facade_colour" || info.descriptor_pooling != 1)
    JANUS_INPUT_ERROR(options.model.string() << ": global_head " << info.global_head << ", descriptor_pooling "
                                             << info.descriptor_pooling
                                             << ". Violated constraint: a cell VLAD is fitted for a facade_colour "
                                                "model on its network's own cells (descriptor_pooling 1)");
  struct Frames {
    const Dataset* dataset;
    std::string traverse, camera;
    long count;
  };
  std::vector<Dataset> datasets;
  datasets.reserve(options.datasets.size());
  for (const auto& d : options.datasets) datasets.push_back(Dataset::Open(d));
  std::vector<Frames> lists;
  long frames = 0;
  for (const Dataset& ds : datasets)
    for (const std::string& c : options.cameras) {
      const auto [t, cam] = TraverseCamera(c, "janus train vlad --camera");
      const long count = ds.ReadTraverse(t).num_frames;
      lists.push_back({&ds, t, cam, count});
      frames += count;
    }
  if (frames == 0) JANUS_INPUT_ERROR("janus train vlad: no frames. Violated constraint: traverses with frames");
  const int C = info.channels;
  const long per_frame = (options.samples + frames - 1) / frames;
  // The frame index i of all lists in order: (list, frame).
  std::vector<std::pair<size_t, long>> index;
  for (size_t l = 0; l < lists.size(); ++l)
    for (long f = 0; f < lists[l].count; ++f) index.push_back({l, f});
  std::vector<std::vector<float>> sampled(index.size());
  Progress progress("train vlad: cells", frames);
  ParallelFor(frames, threads, [&](long i) {
    const Frames& l = lists[index[i].first];
    const cv::Mat rgb = l.dataset->ReadRgb(l.traverse, l.camera, static_cast<int>(index[i].second));
    const DenseTensor t = model->Extract(rgb);
    const TensorView v = t.View();
    const int cells = v.cells();
    Rng rng(DeriveSeed(options.kmeans.seed, "vlad sample " + std::to_string(i)));
    std::vector<float>& out = sampled[i];
    for (long s = 0; s < std::min<long>(per_frame, cells); ++s) {
      const float* x = v.Cell(std::min(cells - 1, static_cast<int>(rng.Uniform() * cells)));
      double xx = 0;
      for (int k = 0; k < C; ++k) xx += static_cast<double>(x[k]) * x[k];
      if (xx == 0) continue;
      const double n = std::sqrt(xx);
      for (int k = 0; k < C; ++k) out.push_back(static_cast<float>(x[k] / n));
    }
    progress.Tick();
  });
  progress.Finish();
  std::vector<float> points;
  for (const auto& s : sampled) points.insert(points.end(), s.begin(), s.end());
  const SphericalKMeans km = FitSphericalKMeans(points, C, options.kmeans, threads);
  TrainVladSummary summary;
  summary.frames = frames;
  summary.cells = static_cast<long>(points.size() / C);
  summary.mean_cosine = km.mean_cosine;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ModelProvenance provenance = options.provenance;
  provenance.steps = options.kmeans.iterations;
  provenance.training_seconds = summary.seconds;
  provenance.seed = options.kmeans.seed;
  provenance.created = UtcNow();
  if (!options.validation.empty()) summary.before = ValidateGlobal(*model, options.validation, threads);
  model->SetCellVlad(km.centres, options.kmeans.clusters, options.temperature, options.scale, options.dark_scale,
                     provenance);
  if (!options.validation.empty()) summary.after = ValidateGlobal(*model, options.validation, threads);
  model->SaveBesideWeights(options.output);
  summary.model = options.output;
  return summary;
}

PrincipalAxes FitPrincipalAxes(const std::vector<float>& points, int dims, int count, int threads) {
  if (dims < 1 || points.size() % dims != 0)
    JANUS_INPUT_ERROR("principal axes: " << points.size() << " values for points of " << dims
                                         << " dims. Violated constraint: whole points");
  const long n = static_cast<long>(points.size() / dims);
  if (n < 2) JANUS_INPUT_ERROR("principal axes: " << n << " points. Violated constraint: at least 2 points");
  if (count < 1 || count > std::min<long>(dims, n - 1))
    JANUS_INPUT_ERROR("principal axes: " << count << " axes of " << n << " points of " << dims
                                         << " dims. Violated constraint: 1 <= axes <= min(dims, points - 1)");
  for (size_t i = 0; i < points.size(); ++i)
    if (!std::isfinite(points[i]))
      JANUS_INPUT_ERROR("principal axes: value " << i << " is not finite. Violated constraint: finite points");
  PrincipalAxes out;
  std::vector<double> mean(dims, 0.0);
  for (long i = 0; i < n; ++i)
    for (int k = 0; k < dims; ++k) mean[k] += points[i * dims + k];
  for (double& m : mean) m /= static_cast<double>(n);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> X(n, dims);  // The centred points.
  for (long i = 0; i < n; ++i)
    for (int k = 0; k < dims; ++k) X(i, k) = points[i * dims + k] - mean[k];
  const bool gram = n <= dims;
  const long m = gram ? n : dims;
  Eigen::MatrixXd S(m, m);
  // Each entry one dot product in a fixed order, whatever the threads.
  ParallelFor(m, threads, [&](long a) {
    for (long b = a; b < m; ++b) {
      const double d = gram ? X.row(a).dot(X.row(b)) : X.col(a).dot(X.col(b));
      S(a, b) = d;
      S(b, a) = d;
    }
  });
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(S);
  if (eig.info() != Eigen::Success) JANUS_FAILURE("principal axes: the eigen-decomposition did not converge");
  const double total = S.trace();
  out.mean.assign(mean.begin(), mean.end());
  out.axes.resize(static_cast<size_t>(count) * dims);
  double kept = 0;
  for (int p = 0; p < count; ++p) {
    const long j = m - 1 - p;  // Eigenvalues ascend.
    Eigen::VectorXd axis = gram ? Eigen::VectorXd(X.transpose() * eig.eigenvectors().col(j))
                                : Eigen::VectorXd(eig.eigenvectors().col(j));
    const double norm = axis.norm();
    if (norm > 0) axis /= norm;
    Eigen::Index top = 0;
    axis.cwiseAbs().maxCoeff(&top);
    if (axis(top) < 0) axis = -axis;
    for (int k = 0; k < dims; ++k) out.axes[static_cast<size_t>(p) * dims + k] = static_cast<float>(axis(k));
    const double lambda = std::max(0.0, eig.eigenvalues()(j));
    out.variances.push_back(lambda / static_cast<double>(n - 1));
    kept += lambda;
  }
  out.explained = total > 0 ? kept / total : 0;
  return out;
}

void TrainVladProjectionOptions::Check() const {
  JANUS_CHECK_OPTION(TrainVladProjectionOptions, datasets, !datasets.empty());
  JANUS_CHECK_OPTION(TrainVladProjectionOptions, cameras, !cameras.empty());
  JANUS_CHECK_OPTION(TrainVladProjectionOptions, dims, dims >= 1 && dims <= 512);
  JANUS_CHECK_OPTION(TrainVladProjectionOptions, weight, weight > 0 && weight <= 1);
  JANUS_CHECK_OPTION(TrainVladProjectionOptions, samples, samples >= 2 && samples <= 8192 && samples > dims);
  JANUS_CHECK_OPTION(TrainVladProjectionOptions, threads, threads >= 0 && threads <= 1024);
  for (const std::string& c : cameras) TraverseCamera(c, "janus train vlad-projection --camera");
}

TrainVladProjectionSummary TrainVladProjection(const TrainVladProjectionOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const int threads = ResolveThreads(options.threads);
  std::unique_ptr<LearnedModel> model = LearnedModel::Load(options.model);
  const LearnedModelInfo& info = model->info();
  if (!info.HasCellVlad())
    JANUS_INPUT_ERROR(options.model.string() << ": no cell_vlad. Violated constraint: a model with a cell VLAD "
                                                "(janus train vlad)");
  std::vector<Dataset> datasets;
  datasets.reserve(options.datasets.size());
  for (const auto& d : options.datasets) datasets.push_back(Dataset::Open(d));
  struct Frame {
    const Dataset* dataset;
    std::string traverse, camera;
    int frame;
  };
  std::vector<Frame> all;
  for (const Dataset& ds : datasets)
    for (const std::string& c : options.cameras) {
      const auto [t, cam] = TraverseCamera(c, "janus train vlad-projection --camera");
      const int count = ds.ReadTraverse(t).num_frames;
      for (int f = 0; f < count; ++f) all.push_back({&ds, t, cam, f});
    }
  const long frames = static_cast<long>(all.size());
  const long per_half = options.samples / 2;
  const long step = std::max<long>(1, (frames + per_half - 1) / std::max<long>(1, per_half));
  std::vector<Frame> used;
  for (long i = 0; i < frames; i += step) used.push_back(all[i]);
  const long kc = static_cast<long>(info.cell_vlad_clusters) * info.channels;
  if (2 * static_cast<long>(used.size()) <= options.dims)
    JANUS_INPUT_ERROR("janus train vlad-projection: " << 2 * used.size() << " half VLADs for " << options.dims
                                                      << " axes. Violated constraint: more halves than axes");
  std::vector<float> points(static_cast<size_t>(2 * used.size()) * kc);
  Progress progress("train vlad-projection: frames", static_cast<long>(used.size()));
  ParallelFor(static_cast<long>(used.size()), threads, [&](long i) {
    const Frame& f = used[i];
    const DenseTensor t = model->Extract(f.dataset->ReadRgb(f.traverse, f.camera, f.frame));
    const std::vector<float> v = model->HalfCellVlads(t.View());
    std::copy(v.begin(), v.end(), points.begin() + static_cast<size_t>(2 * i) * kc);
    progress.Tick();
  });
  progress.Finish();
  const PrincipalAxes axes = FitPrincipalAxes(points, static_cast<int>(kc), options.dims, threads);
  TrainVladProjectionSummary summary;
  summary.frames = static_cast<long>(used.size());
  summary.halves = 2 * summary.frames;
  summary.explained = axes.explained;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ModelProvenance provenance = options.provenance;
  provenance.steps = 1;
  provenance.training_seconds = summary.seconds;
  provenance.seed = 0;
  provenance.created = UtcNow();
  model->SetVladProjection(axes.mean, axes.axes, options.dims, options.weight, provenance);
  model->SaveBesideWeights(options.output);
  summary.model = options.output;
  return summary;
}

}  // namespace janus::experiments
