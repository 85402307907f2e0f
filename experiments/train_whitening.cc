#include "experiments/train_whitening.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include <Eigen/Eigenvalues>

#include "core/dataset.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"
#include "matcher/learned_features.h"
#include "matcher/learned_model.h"
#include "matcher/parallel.h"
#include "matcher/torch_model_file.h"

namespace fs = std::filesystem;

namespace janus::experiments {

void WhiteningFitOptions::Check() const {
  JANUS_CHECK_OPTION(WhiteningFitOptions, radius_m, radius_m > 0 && radius_m <= 1000);
  JANUS_CHECK_OPTION(WhiteningFitOptions, shrinkage, shrinkage > 0 && shrinkage <= 1);
  JANUS_CHECK_OPTION(WhiteningFitOptions, dims, dims >= 1 && dims <= 8192);
}

namespace {

// The symmetric matrix's eigenvectors as columns, their eigenvalues in descending order.
std::pair<Eigen::VectorXd, Eigen::MatrixXd> DescendingEigen(const Eigen::MatrixXd& a) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(a);
  JANUS_CHECK(solver.info() == Eigen::Success);
  return {solver.eigenvalues().reverse(), solver.eigenvectors().rowwise().reverse()};
}

}  // namespace

Whitening FitWhitening(const std::vector<WhiteningSet>& sets, const WhiteningFitOptions& options) {
  options.Check();
  if (sets.empty()) JANUS_INPUT_ERROR("whitening: no descriptor sets");
  const long D = sets[0].reference.cols();
  long n = 0;
  for (const WhiteningSet& s : sets) {
    if (s.reference.cols() != D || s.query.cols() != D || s.reference.rows() != static_cast<long>(s.reference_xy.size()) ||
        s.query.rows() != static_cast<long>(s.query_xy.size()))
      JANUS_INPUT_ERROR("whitening: " << s.name << ": descriptors of " << s.reference.cols() << " and "
                                      << s.query.cols() << " values, " << D
                                      << " expected, one position a descriptor. Violated constraint: "
                                         "every set alike");
    n += s.reference.rows() + s.query.rows();
  }
  if (D == 0 || n == 0) JANUS_INPUT_ERROR("whitening: no descriptors");
  if (options.dims > D)
    JANUS_INPUT_ERROR("whitening: dims " << options.dims << " for descriptors of " << D
                                         << " values. Violated constraint: dims <= the descriptor's length");
  Whitening w;
  w.mean = Eigen::VectorXd::Zero(D);
  for (const WhiteningSet& s : sets) w.mean += s.reference.colwise().sum().transpose() + s.query.colwise().sum().transpose();
  w.mean /= static_cast<double>(n);
  // The covariance of the positives' differences, summed pair by pair in a fixed order.
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(D, D);
  for (const WhiteningSet& s : sets)
    for (long q = 0; q < s.query.rows(); ++q)
      for (long r = 0; r < s.reference.rows(); ++r) {
        if ((s.query_xy[q] - s.reference_xy[r]).norm() > options.radius_m) continue;
        const Eigen::VectorXd d = (s.query.row(q) - s.reference.row(r)).transpose();
        c.selfadjointView<Eigen::Lower>().rankUpdate(d);
        ++w.positives;
      }
  if (w.positives == 0)
    JANUS_INPUT_ERROR("whitening: no query lies within " << options.radius_m
                                                         << " m of a reference. Violated constraint: positive pairs");
  c = c.selfadjointView<Eigen::Lower>();
  c /= static_cast<double>(w.positives);
  const double s = options.shrinkage;
  c = (1 - s) * c + s * (c.trace() / static_cast<double>(D)) * Eigen::MatrixXd::Identity(D, D);
  const auto [e, v] = DescendingEigen(c);
  if (!(e.minCoeff() > 0))
    JANUS_INPUT_ERROR("whitening: the positives' differences are all zero. Violated constraint: views that differ");
  const Eigen::MatrixXd whiten = v * e.cwiseSqrt().cwiseInverse().asDiagonal() * v.transpose();
  // PCA of the whitened, centred descriptors.
  Eigen::MatrixXd cd = Eigen::MatrixXd::Zero(D, D);
  for (const WhiteningSet& set : sets)
    for (const Eigen::MatrixXd* g : {&set.reference, &set.query}) {
      const Eigen::MatrixXd x = (g->rowwise() - w.mean.transpose()) * whiten.transpose();
      cd.selfadjointView<Eigen::Lower>().rankUpdate(x.transpose());
    }
  cd = cd.selfadjointView<Eigen::Lower>();
  cd /= static_cast<double>(n);
  const Eigen::MatrixXd pca = DescendingEigen(cd).second.leftCols(options.dims);
  w.projection = pca.transpose() * whiten;
  for (long r = 0; r < w.projection.rows(); ++r) {
    Eigen::Index at = 0;
    w.projection.row(r).cwiseAbs().maxCoeff(&at);
    if (w.projection(r, at) < 0) w.projection.row(r) *= -1;
  }
  return w;
}

std::pair<std::string, std::string> TraverseCamera(const std::string& s, const std::string& option) {
  const size_t slash = s.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == s.size() || s.find('/', slash + 1) != std::string::npos)
    JANUS_INPUT_ERROR(option << " '" << s << "'. Violated constraint: traverse/camera, e.g. t0/rear");
  return {s.substr(0, slash), s.substr(slash + 1)};
}

Eigen::MatrixXd ApplyWhitening(const Whitening& w, const Eigen::MatrixXd& g) {
  Eigen::MatrixXd y = (g.rowwise() - w.mean.transpose()) * w.projection.transpose();
  for (long i = 0; i < y.rows(); ++i) {
    const double norm = y.row(i).norm();
    if (norm > 0) y.row(i) /= norm;
  }
  return y;
}

namespace {

// The raw global descriptors (GlobalOfImage, halves exchanged when asked) of a traverse
// camera, as rows, and the frames' positions.
void Describe(const LearnedModel& model, const Dataset& ds, const std::string& traverse, const std::string& camera,
              bool exchange, int threads, Progress* progress, Eigen::MatrixXd* rows, std::vector<Eigen::Vector2d>* xy) {
  const std::vector<FramePose> poses = ds.ReadPoses(traverse);
  const long n = static_cast<long>(poses.size());
  rows->resize(n, model.info().GlobalDescriptorDims());
  ParallelFor(n, threads, [&](long i) {
    const cv::Mat rgb = ds.ReadRgb(traverse, camera, static_cast<int>(i));
    std::vector<float> g = model.GlobalFromImage() ? model.GlobalOfImage(rgb) : model.Global(model.Extract(rgb).View());
    if (exchange) model.ExchangeHalves(g.data());
    for (long d = 0; d < rows->cols(); ++d) (*rows)(i, d) = g[d];
    progress->Tick();
  });
  xy->clear();
  for (const FramePose& p : poses) xy->push_back(p.world_from_vehicle.translation.head<2>());
}

}  // namespace

void TrainWhiteningOptions::Check() const {
  fit.Check();
  JANUS_CHECK_OPTION(TrainWhiteningOptions, datasets, !datasets.empty());
  JANUS_CHECK_OPTION(TrainWhiteningOptions, weight, weight > 0 && weight < 1);
  JANUS_CHECK_OPTION(TrainWhiteningOptions, threads, threads >= 0 && threads <= 1024);
  TraverseCamera(reference, "janus train whitening --reference");
  for (const std::string& q : queries) TraverseCamera(q, "janus train whitening --query");
}

TrainWhiteningSummary TrainWhitening(const TrainWhiteningOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const int threads = ResolveThreads(options.threads);
  std::unique_ptr<LearnedModel> model = LearnedModel::Load(options.model);
  const auto [ref_t, ref_c] = TraverseCamera(options.reference, "janus train whitening --reference");
  struct Job {
    size_t dataset;
    std::string traverse, camera;
  };
  std::vector<Dataset> datasets;
  std::vector<Job> jobs;
  long frames = 0;
  for (size_t d = 0; d < options.datasets.size(); ++d) {
    datasets.push_back(Dataset::Open(options.datasets[d]));
    const Dataset& ds = datasets.back();
    frames += ds.ReadTraverse(ref_t).num_frames;
    std::vector<std::pair<std::string, std::string>> queries;
    for (const std::string& q : options.queries) queries.push_back(TraverseCamera(q, "janus train whitening --query"));
    if (options.queries.empty())
      for (const std::string& t : ds.info().traverses) {
        const TraverseInfo ti = ds.ReadTraverse(t);
        if (t != ref_t && std::find(ti.cameras.begin(), ti.cameras.end(), "front") != ti.cameras.end())
          queries.push_back({t, "front"});
      }
    if (queries.empty())
      JANUS_INPUT_ERROR(options.datasets[d].string() << ": no query traverse with a front camera besides "
                                                     << ref_t << ". Violated constraint: --query or such a traverse");
    for (const auto& [t, c] : queries) {
      jobs.push_back({d, t, c});
      frames += ds.ReadTraverse(t).num_frames;
    }
  }
  Progress progress("train whitening: descriptors", frames);
  std::vector<WhiteningSet> sets;
  long descriptors = 0;
  for (size_t d = 0; d < datasets.size(); ++d) {
    const Dataset& ds = datasets[d];
    Eigen::MatrixXd ref;
    std::vector<Eigen::Vector2d> ref_xy;
    Describe(*model, ds, ref_t, ref_c, false, threads, &progress, &ref, &ref_xy);
    descriptors += ref.rows();
    for (const Job& job : jobs) {
      if (job.dataset != d) continue;
      WhiteningSet s;
      s.name = options.datasets[d].string() + ": " + job.traverse + "/" + job.camera + " vs " + options.reference;
      s.reference = ref;
      s.reference_xy = ref_xy;
      const bool exchange = model->GlobalFromImage() && CamerasLookOpposite(ds, ref_t, ref_c, ds, job.traverse, job.camera);
      Describe(*model, ds, job.traverse, job.camera, exchange, threads, &progress, &s.query, &s.query_xy);
      descriptors += s.query.rows();
      sets.push_back(std::move(s));
    }
  }
  progress.Finish();
  const Whitening w = FitWhitening(sets, options.fit);
  std::vector<float> mean(w.mean.data(), w.mean.data() + w.mean.size());
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> p = w.projection;
  std::vector<float> projection(p.data(), p.data() + p.size());
  TrainWhiteningSummary summary;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ModelProvenance provenance = options.provenance;
  provenance.steps = 0;  // A fit has no optimiser steps.
  provenance.training_seconds = summary.seconds;
  provenance.seed = 0;
  provenance.created = UtcNow();
  if (!options.validation.empty()) summary.before = ValidateGlobal(*model, options.validation, threads);
  model->SetWhitening(std::move(mean), std::move(projection), options.fit.dims, options.weight, provenance);
  if (!options.validation.empty()) summary.after = ValidateGlobal(*model, options.validation, threads);
  model->SaveBesideWeights(options.output);
  summary.model = options.output;
  summary.sets = static_cast<int>(sets.size());
  summary.descriptors = descriptors;
  summary.positives = w.positives;
  return summary;
}

}  // namespace janus::experiments
