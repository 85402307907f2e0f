// What every `janus train <model>` loop shares (features: train_features.h, depth:
// train_depth.h): the learning-rate schedule, photometric augmentation, Ctrl-C / SIGTERM
// handling, checkpoints (model + optimizer + state.yaml written last) and resuming, CSV logs
// and --init-from. The model-file format itself is matcher/torch_model_file.h.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "core/logging.h"
#include "core/rng.h"

// Logs a streamed message at info level: TRAIN_LOG("train: step " << s).
#define TRAIN_LOG(msg)                        \
  do {                                        \
    std::ostringstream train_log_s_;          \
    train_log_s_ << msg;                      \
    JANUS_LOG_INFO("{}", train_log_s_.str()); \
  } while (0)

namespace janus::experiments {

// Base rate x linear warm-up over the first 5 % of `steps`, then cosine decay to 1 %.
double WarmupCosineLearningRate(double base, long steps, long step);

// Photometric augmentation of a BGR image (seeded by rng): blur (25 %), brightness 0.6-1.5,
// contrast 0.7-1.3, saturation 0.5-1.5, gamma 0.7-1.5, tint 0.9-1.1 per channel, Gaussian
// noise up to 0.03.
cv::Mat AugmentPhotometric(const cv::Mat& bgr, Rng& rng);

// While alive, SIGINT and SIGTERM only set a flag (the loop finishes its step, checkpoints
// and returns); the previous handlers come back on destruction.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  bool requested() const;
 private:
  void (*old_int_)(int);
  void (*old_term_)(int);
};

// <checkpoint_dir>, or <output without extension>.ckpt when it is empty.
std::filesystem::path CheckpointDirFor(const std::filesystem::path& output,
                                       const std::filesystem::path& checkpoint_dir);

// state.yaml of a checkpoint folder.
struct TrainCheckpointState {
  long step = 0;
  double seconds = 0;            // Training wall time up to this checkpoint.
  std::string model_weights_id;  // weights_id of <dir>/model.yaml at this step.
};

// Writes <dir>/model.yaml (+ .pt) through save_model (returns the weights_id it wrote),
// <dir>/optimizer.pt, then <dir>/state.yaml last: the checkpoint is whole once that lands.
void SaveTrainCheckpoint(const std::filesystem::path& dir,
                         const std::function<std::string(const std::filesystem::path&)>& save_model,
                         torch::optim::Optimizer& optimizer, long step, double seconds);

// The state of <dir>/state.yaml, or nullopt when there is none (InputError when malformed).
std::optional<TrainCheckpointState> ReadTrainCheckpoint(const std::filesystem::path& dir);

// InputError when the model loaded from <dir>/model.yaml is not the one state.yaml names.
void CheckCheckpointModel(const std::filesystem::path& dir, const TrainCheckpointState& state,
                          const std::string& loaded_weights_id);

// Loads <dir>/optimizer.pt into optimizer when present (InputError when unreadable).
void LoadOptimizerState(const std::filesystem::path& dir, torch::optim::Optimizer& optimizer);

// Sets the learning rate of every parameter group of an Adam optimizer.
void SetAdamLearningRate(torch::optim::Adam& adam, double lr);

// Copies the parameters of the model whose YAML is `init_from` (its .pt beside it) into
// `module` where names and shapes agree; returns how many tensors were copied.
int InitFromModel(torch::nn::Module& module, const std::filesystem::path& init_from);

// Appends one line to a CSV, writing the header first when the file is new.
void AppendCsvLine(const std::filesystem::path& path, const std::string& header, const std::string& line);

}  // namespace janus::experiments
