#include "experiments/train_common.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/io.h"
#include "core/options.h"
#include "matcher/torch_model_file.h"

namespace fs = std::filesystem;

namespace janus::experiments {
namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

}  // namespace

double WarmupCosineLearningRate(double base, long steps, long step) {
  const double warm = std::max(1.0, 0.05 * steps);
  if (step < warm) return base * (step + 1) / warm;
  const double t = std::min(1.0, (step - warm) / std::max(1.0, steps - warm));
  return base * (0.01 + 0.99 * 0.5 * (1 + std::cos(M_PI * t)));
}

cv::Mat AugmentPhotometric(const cv::Mat& bgr, Rng& rng, bool colour) {
  cv::Mat f;
  bgr.convertTo(f, CV_32FC3, 1.0 / 255.0);
  if (rng.Bernoulli(0.25)) {
    const double sigma = rng.Uniform(0.5, 1.5);
    cv::GaussianBlur(f, f, cv::Size(0, 0), sigma);
  }
  const float brightness = static_cast<float>(rng.Uniform(0.6, 1.5));
  const float contrast = static_cast<float>(rng.Uniform(0.7, 1.3));
  const float drawn_saturation = static_cast<float>(rng.Uniform(0.5, 1.5));
  const float saturation = colour ? drawn_saturation : 1.f;
  const float gamma = static_cast<float>(rng.Uniform(0.7, 1.5));
  const float noise = static_cast<float>(rng.Uniform(0.0, 0.03));
  float tint[3];
  for (float& t : tint) {
    const float drawn = static_cast<float>(rng.Uniform(0.9, 1.1));
    t = colour ? drawn : 1.f;
  }
  const cv::Scalar mean = cv::mean(f);
  const float m = static_cast<float>((mean[0] + mean[1] + mean[2]) / 3);
  for (int y = 0; y < f.rows; ++y) {
    float* row = f.ptr<float>(y);
    for (int x = 0; x < f.cols; ++x) {
      float* px = row + 3 * x;
      const float grey = 0.114f * px[0] + 0.587f * px[1] + 0.299f * px[2];
      for (int c = 0; c < 3; ++c) {
        float v = grey + saturation * (px[c] - grey);
        v = m + contrast * (v - m);
        v *= brightness * tint[c];
        v = std::pow(std::clamp(v, 0.f, 1.f), gamma);
        v += noise * static_cast<float>(rng.Normal());
        px[c] = std::clamp(v, 0.f, 1.f);
      }
    }
  }
  cv::Mat out;
  f.convertTo(out, CV_8UC3, 255.0);
  return out;
}

StopOnSignal::StopOnSignal() {
  g_stop = false;
  old_int_ = std::signal(SIGINT, OnSignal);
  old_term_ = std::signal(SIGTERM, OnSignal);
}

StopOnSignal::~StopOnSignal() {
  std::signal(SIGINT, old_int_);
  std::signal(SIGTERM, old_term_);
}

bool StopOnSignal::requested() const { return g_stop; }

fs::path CheckpointDirFor(const fs::path& output, const fs::path& checkpoint_dir) {
  if (!checkpoint_dir.empty()) return checkpoint_dir;
  return fs::path(output).replace_extension(".ckpt");
}

void SaveTrainCheckpoint(const fs::path& dir, const std::function<std::string(const fs::path&)>& save_model,
                         torch::optim::Optimizer& optimizer, long step, double seconds) {
  fs::create_directories(dir);
  const std::string weights_id = save_model(dir / "model.yaml");
  std::ostringstream s;
  torch::serialize::OutputArchive archive;
  optimizer.save(archive);
  archive.save_to(s);
  WriteFileAtomic(dir / "optimizer.pt", s.str());
  std::ostringstream y;
  y << "step: " << step << "\nseconds: " << seconds << "\nmodel_weights_id: " << weights_id << "\n";
  WriteFileAtomic(dir / "state.yaml", y.str());  // Last: the checkpoint is whole once this lands.
}

std::optional<TrainCheckpointState> ReadTrainCheckpoint(const fs::path& dir) {
  if (!fs::exists(dir / "state.yaml")) return std::nullopt;
  YamlMap state(LoadYamlFile(dir / "state.yaml"), (dir / "state.yaml").string());
  TrainCheckpointState s;
  state.Require("step", &s.step);
  state.Require("seconds", &s.seconds);
  state.Require("model_weights_id", &s.model_weights_id);
  state.Finish();
  return s;
}

void CheckCheckpointModel(const fs::path& dir, const TrainCheckpointState& state,
                          const std::string& loaded_weights_id) {
  if (loaded_weights_id != state.model_weights_id)
    JANUS_INPUT_ERROR((dir / "state.yaml").string() << ": key 'model_weights_id' does not match "
                      << (dir / "model.yaml").string() << " (checkpoint written halfway?)");
}

void LoadOptimizerState(const fs::path& dir, torch::optim::Optimizer& optimizer) {
  if (!fs::exists(dir / "optimizer.pt")) return;
  try {
    torch::serialize::InputArchive a;
    a.load_from((dir / "optimizer.pt").string());
    optimizer.load(a);
  } catch (const c10::Error&) {
    JANUS_INPUT_ERROR((dir / "optimizer.pt").string() << ": unreadable optimizer state");
  }
}

void SetAdamLearningRate(torch::optim::Adam& adam, double lr) {
  for (auto& g : adam.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
}

void LossWindow::Add(std::initializer_list<double> values) {
  JANUS_CHECK(values.size() == sums_.size());
  size_t i = 0;
  for (double v : values) sums_[i++] += v;
  ++steps_;
}

void LossWindow::Reset() {
  std::fill(sums_.begin(), sums_.end(), 0.0);
  steps_ = 0;
}

void AppendCsvLine(const fs::path& path, const std::string& header, const std::string& line) {
  const bool fresh = !fs::exists(path);
  std::ofstream f(path, std::ios::app);
  if (fresh) f << header << "\n";
  f << line << "\n";
}

}  // namespace janus::experiments
