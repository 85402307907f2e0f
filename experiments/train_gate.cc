#include "experiments/train_gate.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/dataset.h"
#include "core/error.h"
#include "core/options.h"
#include "core/progress.h"
#include "experiments/train_whitening.h"
#include "matcher/learned_features.h"
#include "matcher/learned_model.h"
#include "matcher/parallel.h"
#include "matcher/torch_model_file.h"

namespace janus::experiments {

LogisticFit FitLogistic(const std::vector<std::vector<double>>& x, const std::vector<int>& y, int iterations,
                        double learning_rate, double l2) {
  if (x.empty() || x.size() != y.size())
    JANUS_INPUT_ERROR("logistic fit: " << x.size() << " rows and " << y.size()
                                       << " labels. Violated constraint: as many labels as rows, at least one");
  const size_t n = x.size(), d = x[0].size();
  long ones = 0;
  for (size_t i = 0; i < n; ++i) {
    if (x[i].size() != d) JANUS_INPUT_ERROR("logistic fit: row " << i << " has " << x[i].size() << " values, not " << d);
    ones += y[i] == 1;
  }
  if (ones == 0 || ones == static_cast<long>(n))
    JANUS_INPUT_ERROR("logistic fit: " << ones << " of " << n
                                       << " rows are positive. Violated constraint: both classes present");
  LogisticFit f;
  f.mean.assign(d, 0.0);
  f.std.assign(d, 0.0);
  for (const auto& r : x)
    for (size_t k = 0; k < d; ++k) f.mean[k] += r[k] / n;
  for (const auto& r : x)
    for (size_t k = 0; k < d; ++k) f.std[k] += (r[k] - f.mean[k]) * (r[k] - f.mean[k]) / n;
  for (double& s : f.std) s = std::max(std::sqrt(s), 1e-9);
  std::vector<std::vector<double>> z(n, std::vector<double>(d));
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < d; ++k) z[i][k] = (x[i][k] - f.mean[k]) / f.std[k];
  f.weights.assign(d, 0.0);
  std::vector<double> g(d);
  for (int it = 0; it < iterations; ++it) {
    std::fill(g.begin(), g.end(), 0.0);
    double gb = 0;
    for (size_t i = 0; i < n; ++i) {
      double s = f.bias;
      for (size_t k = 0; k < d; ++k) s += f.weights[k] * z[i][k];
      const double e = 1 / (1 + std::exp(-s)) - y[i];
      for (size_t k = 0; k < d; ++k) g[k] += e * z[i][k];
      gb += e;
    }
    for (size_t k = 0; k < d; ++k) f.weights[k] -= learning_rate * (g[k] / n + l2 * f.weights[k]);
    f.bias -= learning_rate * gb / n;
  }
  long right = 0;
  for (size_t i = 0; i < n; ++i) {
    double s = f.bias;
    for (size_t k = 0; k < d; ++k) s += f.weights[k] * z[i][k];
    right += (s > 0) == (y[i] == 1);
  }
  f.accuracy = static_cast<double>(right) / n;
  return f;
}

BlockWeightFit FitBlockWeights(const std::vector<BlockSimilaritySet>& sets, int iterations, double learning_rate,
                               double temperature) {
  if (sets.empty()) JANUS_INPUT_ERROR("block weights: no query set. Violated constraint: at least one");
  const size_t J = sets[0].components.size();
  long queries = 0;
  for (const auto& s : sets) {
    if (s.components.size() != J || J == 0)
      JANUS_INPUT_ERROR("block weights: sets of " << J << " and " << s.components.size()
                                                  << " blocks. Violated constraint: the same blocks in every set");
    for (long q = 0; q < s.positives.rows(); ++q) queries += s.positives.row(q).any();
  }
  if (queries == 0) JANUS_INPUT_ERROR("block weights: no query has a positive reference. Violated constraint: some do");
  std::vector<double> theta(J, std::log(1 / temperature)), m(J, 0.0), v(J, 0.0);
  auto loss_grad = [&](std::vector<double>* grad) {
    std::vector<double> w(J);
    for (size_t j = 0; j < J; ++j) w[j] = std::exp(theta[j]);
    std::fill(grad->begin(), grad->end(), 0.0);
    double loss = 0;
    for (const auto& s : sets) {
      const long Q = s.positives.rows(), R = s.positives.cols();
      Eigen::MatrixXd S = Eigen::MatrixXd::Zero(Q, R);
      for (size_t j = 0; j < J; ++j) S += w[j] * s.components[j];
      for (long q = 0; q < Q; ++q) {
        if (!s.positives.row(q).any()) continue;
        const double top = S.row(q).maxCoeff();
        Eigen::ArrayXd e = (S.row(q).array() - top).exp();
        const double all = e.sum();
        double pos = 0;
        for (long r = 0; r < R; ++r) pos += s.positives(q, r) ? e(r) : 0.0;
        loss += std::log(all) - std::log(pos);
        for (long r = 0; r < R; ++r) {
          const double d = e(r) / all - (s.positives(q, r) ? e(r) / pos : 0.0);
          if (d == 0) continue;
          for (size_t j = 0; j < J; ++j) (*grad)[j] += d * s.components[j](q, r);
        }
      }
    }
    for (size_t j = 0; j < J; ++j) (*grad)[j] *= w[j] / queries;
    return loss / queries;
  };
  BlockWeightFit fit;
  std::vector<double> g(J);
  for (int it = 0; it < iterations; ++it) {
    const double loss = loss_grad(&g);
    if (it == 0) fit.first_loss = loss;
    for (size_t j = 0; j < J; ++j) {
      m[j] = 0.9 * m[j] + 0.1 * g[j];
      v[j] = 0.999 * v[j] + 0.001 * g[j] * g[j];
      const double mh = m[j] / (1 - std::pow(0.9, it + 1)), vh = v[j] / (1 - std::pow(0.999, it + 1));
      theta[j] -= learning_rate * mh / (std::sqrt(vh) + 1e-8);
    }
  }
  fit.last_loss = loss_grad(&g);
  for (size_t j = 0; j < J; ++j) fit.weights.push_back(std::exp(theta[j]) * temperature);
  return fit;
}

void TrainGateOptions::Check() const {
  JANUS_CHECK_OPTION(TrainGateOptions, datasets, !datasets.empty());
  JANUS_CHECK_OPTION(TrainGateOptions, condition, !condition.empty());
  JANUS_CHECK_OPTION(TrainGateOptions, radius_m, radius_m > 0 && radius_m <= 1e4);
  JANUS_CHECK_OPTION(TrainGateOptions, iterations, iterations >= 1 && iterations <= 100000);
  JANUS_CHECK_OPTION(TrainGateOptions, learning_rate, learning_rate > 0 && learning_rate <= 10);
  JANUS_CHECK_OPTION(TrainGateOptions, threads, threads >= 0 && threads <= 1024);
  TraverseCamera(reference, "janus train gate --reference");
}

namespace {

struct Described {
  std::vector<std::vector<float>> global;
  std::vector<std::vector<double>> features;
  std::vector<bool> dark;
  std::vector<Eigen::Vector2d> xy;
};

Described Describe(const LearnedModel& model, const Dataset& ds, const std::string& traverse,
                   const std::string& camera, bool exchange, int threads, Progress* progress) {
  const std::vector<FramePose> poses = ds.ReadPoses(traverse);
  const long n = static_cast<long>(poses.size());
  Described d;
  d.global.resize(n);
  d.features.resize(n);
  d.dark.resize(n);
  std::vector<char> dark(n);
  ParallelFor(n, threads, [&](long i) {
    const cv::Mat rgb = ds.ReadRgb(traverse, camera, static_cast<int>(i));
    d.global[i] = model.GlobalOfImage(rgb);
    if (exchange) model.ExchangeHalves(d.global[i].data());
    d.features[i] = ImageConditionFeatures(rgb);
    dark[i] = model.TooDark(rgb);
    progress->Tick();
  });
  for (long i = 0; i < n; ++i) d.dark[i] = dark[i];
  for (const FramePose& p : poses) d.xy.push_back(p.world_from_vehicle.translation.head<2>());
  return d;
}

}  // namespace

TrainGateSummary TrainGate(const TrainGateOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const int threads = ResolveThreads(options.threads);
  std::unique_ptr<LearnedModel> model = LearnedModel::Load(options.model);
  const LearnedModelInfo& info = model->info();
  if (!info.HasCellVlad() || info.global_half_mean_weight <= 0 || info.HasGate())
    JANUS_INPUT_ERROR(options.model.string()
                      << ": a condition gate weights the blocks of a model with half means and a cell VLAD and no "
                         "gate yet. Violated constraint: cell_vlad and global_half_mean_weight set, no gate_condition");
  const auto [ref_t, ref_c] = TraverseCamera(options.reference, "janus train gate --reference");
  std::vector<Dataset> datasets;
  datasets.reserve(options.datasets.size());
  long frames = 0;
  for (const auto& p : options.datasets) {
    datasets.push_back(Dataset::Open(p));
    for (const std::string& t : datasets.back().info().traverses) frames += datasets.back().ReadTraverse(t).num_frames;
  }
  Progress progress("train gate: descriptors", frames);
  const auto blocks = info.GlobalBlocks();
  std::vector<std::vector<double>> x;
  std::vector<int> y;
  std::vector<BlockSimilaritySet> sets;
  TrainGateSummary summary;
  for (size_t d = 0; d < datasets.size(); ++d) {
    const Dataset& ds = datasets[d];
    const TraverseInfo rt = ds.ReadTraverse(ref_t);
    const Described ref = Describe(*model, ds, ref_t, ref_c, false, threads, &progress);
    for (size_t i = 0; i < ref.features.size(); ++i) x.push_back(ref.features[i]), y.push_back(rt.condition == options.condition);
    for (const std::string& t : ds.info().traverses) {
      const TraverseInfo ti = ds.ReadTraverse(t);
      if (std::find(ti.cameras.begin(), ti.cameras.end(), "front") == ti.cameras.end() || (t == ref_t && ref_c == "front"))
        continue;
      const bool exchange = CamerasLookOpposite(ds, ref_t, ref_c, ds, t, "front");
      const Described q = Describe(*model, ds, t, "front", exchange, threads, &progress);
      const bool target = ti.condition == options.condition;
      for (size_t i = 0; i < q.features.size(); ++i) x.push_back(q.features[i]), y.push_back(target);
      if (!target) continue;
      std::vector<long> bright;
      for (size_t i = 0; i < q.dark.size(); ++i)
        if (!q.dark[i]) bright.push_back(static_cast<long>(i));
      if (bright.empty()) continue;
      BlockSimilaritySet s;
      const long Q = static_cast<long>(bright.size()), R = static_cast<long>(ref.global.size());
      s.positives.resize(Q, R);
      for (const auto& [offset, length] : blocks) {
        Eigen::MatrixXd c(Q, R);
        for (long a = 0; a < Q; ++a)
          for (long r = 0; r < R; ++r) {
            double dot = 0;
            const float* u = q.global[bright[a]].data() + offset;
            const float* w = ref.global[r].data() + offset;
            for (int k = 0; k < length; ++k) dot += static_cast<double>(u[k]) * w[k];
            c(a, r) = dot;
          }
        s.components.push_back(std::move(c));
      }
      // The weights apply to the query's descriptor as GlobalOfImage gives it, before any
      // exchange: an exchanged query's VLAD block of its own left half sits where the right
      // half's is, so its components are put back in the order of the query's own blocks.
      if (exchange) {
        const int K = info.cell_vlad_clusters, first = static_cast<int>(blocks.size()) - 2 * K;
        for (int k = 0; k < K; ++k) std::swap(s.components[first + k], s.components[first + K + k]);
      }
      for (long a = 0; a < Q; ++a)
        for (long r = 0; r < R; ++r) s.positives(a, r) = (q.xy[bright[a]] - ref.xy[r]).norm() <= options.radius_m;
      summary.queries += Q;
      sets.push_back(std::move(s));
    }
  }
  progress.Finish();
  const LogisticFit gate = FitLogistic(x, y);
  const BlockWeightFit weights = FitBlockWeights(sets, options.iterations, options.learning_rate);
  summary.images = static_cast<long>(x.size());
  for (int v : y) summary.condition_images += v;
  summary.gate_accuracy = gate.accuracy;
  summary.first_loss = weights.first_loss;
  summary.last_loss = weights.last_loss;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ModelProvenance provenance = options.provenance;
  provenance.steps = options.iterations;
  provenance.training_seconds = summary.seconds;
  provenance.seed = 0;
  provenance.created = UtcNow();
  model->SetGate(options.condition, gate.mean, gate.std, gate.weights, gate.bias, weights.weights, provenance);
  model->SaveBesideWeights(options.output);
  summary.model = options.output;
  return summary;
}

}  // namespace janus::experiments
