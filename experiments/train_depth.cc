#include "experiments/train_depth.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "core/dataset.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/rng.h"
#include "experiments/train_common.h"
#include "matcher/depth/depth_net.h"
#include "matcher/parallel.h"

namespace fs = std::filesystem;

namespace janus::experiments {
namespace {

constexpr int kSkyLabel = 1;  // dataset.yaml's label of the sky (depth 0 in the renderings).

// One frame at the model's input size: the image and its target, per pixel the gt depth in
// metres (> 0), kFar for sky and pixels beyond max_depth_m, 0 for no information.
constexpr float kFar = -1.f;
struct Sample {
  cv::Mat rgb;     // CV_8UC3 BGR, input size.
  cv::Mat target;  // CV_32FC1, input size.
  bool night = false;
};

struct FrameRef {
  int dataset = 0;
  std::string traverse, camera;
  int frame = 0;
  bool night = false;
};

// Every (traverse, camera, frame) with rgb and gt depth.
std::vector<FrameRef> ListFrames(const std::vector<fs::path>& roots) {
  std::vector<FrameRef> refs;
  for (size_t d = 0; d < roots.size(); ++d) {
    const Dataset ds = Dataset::Open(roots[d]);
    for (const std::string& t : ds.info().traverses) {
      const TraverseInfo ti = ds.ReadTraverse(t);
      const auto night = ti.condition_params.find("night");
      const bool is_night = night != ti.condition_params.end() && night->second >= 0.5;
      for (const std::string& c : ti.cameras) {
        if (!ds.HasDepth(t, c)) continue;
        for (int f = 0; f < ti.num_frames; ++f) refs.push_back({static_cast<int>(d), t, c, f, is_night});
      }
    }
  }
  return refs;
}

// The target of one frame: gt depth resized (nearest: no depth invented across edges).
cv::Mat MakeTarget(const cv::Mat& gt, const cv::Mat& labels, const DepthModelInfo& info) {
  cv::Mat t(gt.size(), CV_32FC1, cv::Scalar(0));
  for (int r = 0; r < gt.rows; ++r)
    for (int c = 0; c < gt.cols; ++c) {
      const float g = gt.at<float>(r, c);
      if (g > info.max_depth_m) t.at<float>(r, c) = kFar;
      else if (g > 0) t.at<float>(r, c) = std::max<float>(g, static_cast<float>(info.min_depth_m));
      else if (!labels.empty() && labels.at<uint8_t>(r, c) == kSkyLabel) t.at<float>(r, c) = kFar;
    }
  const cv::Size size(info.input_width, info.input_height);
  if (t.size() != size) cv::resize(t, t, size, 0, 0, cv::INTER_NEAREST);
  return t;
}

std::vector<Sample> LoadSamples(const std::vector<fs::path>& roots, const std::vector<FrameRef>& refs,
                                const DepthModelInfo& info, int threads, const std::string& label) {
  std::vector<Dataset> datasets;
  for (const auto& r : roots) datasets.push_back(Dataset::Open(r));
  std::vector<Sample> samples(refs.size());
  Progress progress(label, static_cast<long>(refs.size()));
  const cv::Size size(info.input_width, info.input_height);
  ParallelFor(static_cast<long>(refs.size()), threads, [&](long i) {
    const FrameRef& f = refs[i];
    const Dataset& ds = datasets[f.dataset];
    cv::Mat rgb = ds.ReadRgb(f.traverse, f.camera, f.frame);
    if (rgb.size() != size) cv::resize(rgb, rgb, size, 0, 0, cv::INTER_AREA);
    const cv::Mat labels = ds.HasLabels(f.traverse, f.camera) ? ds.ReadLabels(f.traverse, f.camera, f.frame) : cv::Mat();
    samples[i].rgb = rgb;
    samples[i].target = MakeTarget(ds.ReadDepth(f.traverse, f.camera, f.frame), labels, info);
    samples[i].night = f.night;
    progress.Tick();
  });
  progress.Finish();
  return samples;
}

struct StepLoss {
  torch::Tensor total;
  double si = 0, smooth = 0, far = 0;
};

StepLoss Loss(DepthNet& net, const torch::Tensor& input, const torch::Tensor& target,
              const TrainDepthOptions& o) {
  const torch::Tensor z = net->Forward(input);  // [B, 1, H, W] log depth.
  const torch::Tensor valid = (target > 0).to(torch::kFloat32);
  const torch::Tensor far = (target == kFar).to(torch::kFloat32);
  // Scale-invariant log loss per image, averaged over the images that have gt.
  const torch::Tensor e = (z - torch::log(target.clamp_min(1e-3))) * valid;
  const torch::Tensor n = valid.sum({1, 2, 3});
  const torch::Tensor has = (n > 0).to(torch::kFloat32);
  const torch::Tensor nn = n.clamp_min(1);
  const torch::Tensor mean_e = e.sum({1, 2, 3}) / nn;
  const torch::Tensor si_img = (e * e).sum({1, 2, 3}) / nn - o.si_lambda * mean_e * mean_e;
  const torch::Tensor si = (si_img * has).sum() / has.sum().clamp_min(1);
  // Far hinge.
  const double log_far = std::log(0.9 * o.model.max_depth_m);
  const torch::Tensor far_loss = (torch::relu(log_far - z) * far).sum() / far.sum().clamp_min(1);
  // Edge-aware smoothness of z, weighted by the image gradient (channel mean, [0, 1]).
  const torch::Tensor mean = torch::tensor(std::vector<float>(o.model.mean.begin(), o.model.mean.end())).view({1, 3, 1, 1});
  const torch::Tensor sd = torch::tensor(std::vector<float>(o.model.std.begin(), o.model.std.end())).view({1, 3, 1, 1});
  const torch::Tensor img = input * sd + mean;
  using torch::indexing::None;
  using torch::indexing::Slice;
  const torch::Tensor zx = (z.index({Slice(), Slice(), Slice(), Slice(1, None)}) - z.index({Slice(), Slice(), Slice(), Slice(None, -1)})).abs();
  const torch::Tensor zy = (z.index({Slice(), Slice(), Slice(1, None), Slice()}) - z.index({Slice(), Slice(), Slice(None, -1), Slice()})).abs();
  const torch::Tensor ix = (img.index({Slice(), Slice(), Slice(), Slice(1, None)}) - img.index({Slice(), Slice(), Slice(), Slice(None, -1)})).abs().mean(1, true);
  const torch::Tensor iy = (img.index({Slice(), Slice(), Slice(1, None), Slice()}) - img.index({Slice(), Slice(), Slice(None, -1), Slice()})).abs().mean(1, true);
  const torch::Tensor smooth = (zx * torch::exp(-ix)).mean() + (zy * torch::exp(-iy)).mean();
  StepLoss out;
  out.total = si + o.far_weight * far_loss + o.smoothness_weight * smooth;
  out.si = si.item<double>();
  out.far = far_loss.item<double>();
  out.smooth = smooth.item<double>();
  return out;
}

// The input and target tensors of a batch.
void BatchTensors(const std::vector<Sample>& samples, const std::vector<int>& idx, const std::vector<bool>& flip,
                  bool augment, const DepthModelInfo& info, Rng& rng, torch::Tensor* input, torch::Tensor* target) {
  std::vector<cv::Mat> images(idx.size());
  const long H = info.input_height, W = info.input_width;
  *target = torch::empty({static_cast<long>(idx.size()), 1, H, W});
  for (size_t b = 0; b < idx.size(); ++b) {
    cv::Mat rgb = samples[idx[b]].rgb, t = samples[idx[b]].target;
    if (flip[b]) {
      cv::flip(rgb, rgb, 1);
      cv::flip(t, t, 1);
    }
    images[b] = augment ? AugmentPhotometric(rgb, rng) : rgb;
    cv::Mat tc = t.isContinuous() ? t : t.clone();
    std::memcpy(target->data_ptr<float>() + b * H * W, tc.ptr<float>(0), H * W * sizeof(float));
  }
  *input = DepthImagesToInput(images, info);
}

DepthValidationPoint Validate(const DepthModel& model, const std::vector<Sample>& val_samples,
                              const std::vector<cv::Mat>& val_gt, double max_depth_m) {
  struct Acc {
    double abs_rel = 0, sq = 0, metric_abs_rel = 0;
    long n = 0, d1 = 0;
  } all, day, night;
  for (size_t i = 0; i < val_samples.size(); ++i) {
    const cv::Mat& gt = val_gt[i];
    const cv::Mat pred = model.Predict(val_samples[i].rgb);
    cv::Mat p;
    cv::resize(pred, p, gt.size(), 0, 0, cv::INTER_LINEAR);
    std::vector<float> pv, gv;
    for (int r = 0; r < gt.rows; ++r)
      for (int c = 0; c < gt.cols; ++c) {
        const float g = gt.at<float>(r, c);
        if (g > 0 && g <= max_depth_m) pv.push_back(p.at<float>(r, c)), gv.push_back(g);
      }
    if (pv.empty()) continue;
    std::vector<float> ps = pv, gs = gv;
    std::nth_element(ps.begin(), ps.begin() + ps.size() / 2, ps.end());
    std::nth_element(gs.begin(), gs.begin() + gs.size() / 2, gs.end());
    const double scale = gs[gs.size() / 2] / ps[ps.size() / 2];
    for (Acc* a : {&all, val_samples[i].night ? &night : &day}) {
      for (size_t k = 0; k < pv.size(); ++k) {
        const double s = scale * pv[k], g = gv[k];
        a->abs_rel += std::abs(s - g) / g;
        a->sq += (s - g) * (s - g);
        a->metric_abs_rel += std::abs(pv[k] - g) / g;
        a->d1 += std::max(s / g, g / s) < 1.25;
        ++a->n;
      }
    }
  }
  DepthValidationPoint v;
  v.frames = static_cast<int>(val_samples.size());
  auto mean = [](double s, long n) { return n > 0 ? s / n : std::nan(""); };
  v.abs_rel = mean(all.abs_rel, all.n);
  v.rmse = std::sqrt(mean(all.sq, all.n));
  v.delta1 = mean(static_cast<double>(all.d1), all.n);
  v.abs_rel_metric = mean(all.metric_abs_rel, all.n);
  v.abs_rel_day = mean(day.abs_rel, day.n);
  v.delta1_day = mean(static_cast<double>(day.d1), day.n);
  v.abs_rel_night = mean(night.abs_rel, night.n);
  v.delta1_night = mean(static_cast<double>(night.d1), night.n);
  return v;
}

}  // namespace

void TrainDepthOptions::Check() const {
  JANUS_CHECK_OPTION(TrainDepthOptions, datasets, !datasets.empty());
  JANUS_CHECK_OPTION(TrainDepthOptions, output, !output.empty() && output.extension() == ".yaml");
  JANUS_CHECK_OPTION(TrainDepthOptions, steps, steps >= 1 && steps <= 10000000);
  JANUS_CHECK_OPTION(TrainDepthOptions, max_minutes, max_minutes >= 0);
  JANUS_CHECK_OPTION(TrainDepthOptions, batch, batch >= 1 && batch <= 256);
  JANUS_CHECK_OPTION(TrainDepthOptions, learning_rate, learning_rate > 0 && learning_rate < 1);
  JANUS_CHECK_OPTION(TrainDepthOptions, si_lambda, si_lambda >= 0 && si_lambda <= 1);
  JANUS_CHECK_OPTION(TrainDepthOptions, smoothness_weight, smoothness_weight >= 0 && std::isfinite(smoothness_weight));
  JANUS_CHECK_OPTION(TrainDepthOptions, far_weight, far_weight >= 0 && std::isfinite(far_weight));
  JANUS_CHECK_OPTION(TrainDepthOptions, validate_every, validate_every >= 0);
  JANUS_CHECK_OPTION(TrainDepthOptions, validation_frames, validation_frames >= 1);
  JANUS_CHECK_OPTION(TrainDepthOptions, validation_max_depth_m, validation_max_depth_m > 0 && std::isfinite(validation_max_depth_m));
  JANUS_CHECK_OPTION(TrainDepthOptions, checkpoint_every, checkpoint_every >= 1);
  JANUS_CHECK_OPTION(TrainDepthOptions, threads, threads >= 0 && threads <= 256);
  model.Check();
}

TrainDepthSummary TrainDepth(const TrainDepthOptions& options) {
  options.Check();
  const TrainDepthOptions& o = options;
  const int threads = ResolveThreads(o.threads);
  torch::set_num_threads(threads);
  const fs::path ckpt = CheckpointDirFor(o.output, o.checkpoint_dir);

  TrainCheckpointState start;
  const std::unique_ptr<DepthModel> model = StartTraining<DepthModel>(o, ckpt, "train depth", &start);
  const DepthModelInfo& info = model->info();
  DepthNet net = model->holder().net;
  net->train();
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(o.learning_rate));
  if (start.step > 0) LoadOptimizerState(ckpt, adam);

  const std::vector<FrameRef> refs = ListFrames(o.datasets);
  if (refs.empty()) JANUS_INPUT_ERROR("train depth: no traverse camera with gt depth in the training datasets");
  const std::vector<Sample> samples = LoadSamples(o.datasets, refs, info, threads, "train depth: loading frames");
  std::vector<Sample> val_samples;
  std::vector<cv::Mat> val_gt;
  if (!o.validation.empty()) {
    const std::vector<FrameRef> all = ListFrames({o.validation});
    if (all.empty()) JANUS_INPUT_ERROR(o.validation.string() << ": validation dataset has no camera with gt depth");
    std::vector<FrameRef> pick;
    const size_t n = std::min<size_t>(o.validation_frames, all.size());
    for (size_t i = 0; i < n; ++i) pick.push_back(all[i * all.size() / n]);
    val_samples = LoadSamples({o.validation}, pick, info, threads, "train depth: loading validation frames");
    const Dataset vds = Dataset::Open(o.validation);
    for (const FrameRef& f : pick) val_gt.push_back(vds.ReadDepth(f.traverse, f.camera, f.frame));
  }

  TrainingLoopState<TrainDepthSummary> run(ckpt, start.step);
  auto elapsed = [&] { return run.elapsed(); };
  auto validate = [&](long step) {
    if (val_samples.empty()) return;
    net->eval();
    DepthValidationPoint v = Validate(*model, val_samples, val_gt, o.validation_max_depth_m);
    net->train();
    v.step = step;
    run.summary.validation.push_back(v);
    TRAIN_LOG("train depth: step " << step << " validation (" << v.frames << " frames, gt <= "
              << o.validation_max_depth_m << " m, median-scaled): abs_rel " << v.abs_rel << " delta1 "
              << v.delta1 << " (day " << v.abs_rel_day << " / " << v.delta1_day << ", night "
              << v.abs_rel_night << " / " << v.delta1_night << "), metric abs_rel " << v.abs_rel_metric);
    std::ostringstream l;
    l << step << "," << v.abs_rel << "," << v.rmse << "," << v.delta1 << "," << v.abs_rel_day << ","
      << v.delta1_day << "," << v.abs_rel_night << "," << v.delta1_night << "," << v.abs_rel_metric << ","
      << v.frames;
    AppendCsvLine(run.val_csv,
                  "step,abs_rel,rmse,delta1,abs_rel_day,delta1_day,abs_rel_night,delta1_night,abs_rel_metric,frames",
                  l.str());
  };
  auto save = [&](long step) {
    SaveTrainingCheckpoint(*model, ckpt, adam, step, [&] { return start.seconds + elapsed(); });
  };

  Progress progress("train depth (steps)", o.steps - start.step, 10.0);
  long step = start.step;
  LossWindow window(3);  // scale-invariant, far hinge, smoothness
  for (; step < o.steps; ++step) {
    if (TrainingMustStop(run.stop, o.max_minutes, elapsed())) {
      run.summary.interrupted = true;
      break;
    }
    Rng rng(DeriveSeed(o.seed, "train-depth-step-" + std::to_string(step)));
    std::vector<int> idx(o.batch);
    std::vector<bool> flip(o.batch);
    for (int b = 0; b < o.batch; ++b) {
      idx[b] = rng.UniformInt(0, static_cast<int>(samples.size()) - 1);
      flip[b] = o.flip && rng.Bernoulli(0.5);
    }
    torch::Tensor input, target;
    BatchTensors(samples, idx, flip, o.augment, info, rng, &input, &target);
    SetAdamLearningRate(adam, WarmupCosineLearningRate(o.learning_rate, o.steps, step));
    adam.zero_grad();
    StepLoss loss = Loss(net, input, target, o);
    loss.total.backward();
    adam.step();
    const double total = loss.si + o.far_weight * loss.far + o.smoothness_weight * loss.smooth;
    if (!std::isfinite(total)) JANUS_FAILURE("train depth: loss is " << total << " at step " << step);
    run.losses.push_back(total);
    window.Add({loss.si, loss.far, loss.smooth});
    progress.Tick();
    if ((step + 1) % 25 == 0) {
      const double lr = WarmupCosineLearningRate(o.learning_rate, o.steps, step);
      std::ostringstream l;
      l << step + 1 << "," << window.Mean(0) << "," << window.Mean(1) << "," << window.Mean(2) << "," << lr << ","
        << start.seconds + elapsed();
      AppendCsvLine(run.log_csv, "step,scale_invariant,far_hinge,smoothness,learning_rate,seconds", l.str());
      TRAIN_LOG("train depth: step " << step + 1 << "/" << o.steps << " si " << window.Mean(0) << " far "
                                     << window.Mean(1) << " smooth " << window.Mean(2) << " lr " << lr);
      window.Reset();
    }
    CheckpointAndValidate(o, step, save, validate);
  }
  FinishTraining(o, step, progress, *model, run.losses, save, validate, elapsed, &run.summary);
  return run.summary;
}

}  // namespace janus::experiments
