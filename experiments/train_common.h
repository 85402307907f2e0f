// What every `janus train <model>` loop shares (features: train_features.h, depth:
// train_depth.h): the learning-rate schedule, photometric augmentation, Ctrl-C / SIGTERM
// handling, checkpoints (model + optimizer + state.yaml written last) and resuming, CSV logs,
// --init-from, and the start and end of the step loop. The model-file format itself is
// matcher/torch_model_file.h.
#pragma once

#include <chrono>
#include <filesystem>
#include <algorithm>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "core/logging.h"
#include "core/progress.h"
#include "core/rng.h"
#include "matcher/torch_model_file.h"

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
// noise up to 0.03. With colour false the saturation and the tint stay 1 (the hues and the
// channels' ratios of the image are kept); the same numbers are drawn from rng either way.
cv::Mat AugmentPhotometric(const cv::Mat& bgr, Rng& rng, bool colour = true);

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

// Running sums of a training run's loss terms over the steps since the last log line (every
// 25 steps: a row of train_log.csv and a progress message), in the order the trainer names
// them: Add one value per term each step, Mean(term) since the last Reset.
class LossWindow {
 public:
  explicit LossWindow(size_t terms) : sums_(terms, 0.0) {}
  void Add(std::initializer_list<double> values);
  double Mean(size_t term) const { return sums_.at(term) / steps_; }
  void Reset();

 private:
  std::vector<double> sums_;
  int steps_ = 0;
};

// Appends one line to a CSV, writing the header first when the file is new.
void AppendCsvLine(const std::filesystem::path& path, const std::string& header, const std::string& line);

// ---------------------------------------------------------------------------- the loop
// What both trainers do around their step: `Model` is LearnedModel or DepthModel (Create,
// Load, Save, weights_id, info, mutable_info, holder().net), `Options` their options
// (model, seed, resume, init_from, steps, max_minutes, output), `Summary` their summary
// (steps, seconds, model, first_loss, last_loss, validation with a .step each).

// The model a run starts from: the checkpoint in `ckpt` when o.resume and there is one
// (*start: its state), else a new one from o.model seeded by o.seed and initialised from
// each of o.init_from in turn. Either way the run's seed and o.model's provenance (command,
// worlds, janus version) go into its info. `who` starts the log lines ("train depth").
template <class Model, class Options>
std::unique_ptr<Model> StartTraining(const Options& o, const std::filesystem::path& ckpt,
                                     const std::string& who, TrainCheckpointState* start) {
  std::unique_ptr<Model> model;
  const std::optional<TrainCheckpointState> state = o.resume ? ReadTrainCheckpoint(ckpt) : std::nullopt;
  if (state) {
    *start = *state;
    model = Model::Load(ckpt / "model.yaml");
    CheckCheckpointModel(ckpt, *start, model->weights_id());
    TRAIN_LOG(who << ": resuming from " << ckpt.string() << " at step " << start->step);
  } else {
    if (o.resume) TRAIN_LOG(who << ": no checkpoint in " << ckpt.string() << ", starting afresh");
    model = Model::Create(o.model, o.seed);
    if (o.init_average && !o.init_from.empty()) {
      // Every model loaded with every check of its own kind, then each tensor averaged.
      std::vector<std::unique_ptr<Model>> loaded;
      std::vector<const torch::nn::Module*> nets;
      for (const std::filesystem::path& from : o.init_from) {
        loaded.push_back(Model::Load(from));
        nets.push_back(loaded.back()->holder().net.get());
      }
      const int n = AverageMatching(*model->holder().net, nets);
      TRAIN_LOG(who << ": initialised " << n << " tensors as the mean of " << o.init_from.size() << " models");
    } else {
      for (const std::filesystem::path& from : o.init_from) {
        // The model is loaded with every check of its own kind (Model::Load), then its
        // tensors copied where names and shapes agree.
        const int n = CopyMatching(*model->holder().net, *Model::Load(from)->holder().net);
        TRAIN_LOG(who << ": initialised " << n << " tensors from " << from.string());
      }
    }
  }
  model->mutable_info().seed = o.seed;
  model->mutable_info().command = o.model.command;
  model->mutable_info().training_worlds = o.model.training_worlds;
  model->mutable_info().janus_version = o.model.janus_version;
  return model;
}

// What a training loop keeps beside its model and optimiser: the SIGINT/SIGTERM watch, the
// wall clock of this run, the CSV logs in the checkpoint folder (created here), the total
// loss of every step and the summary it returns (first_step = where it starts).
template <class Summary>
struct TrainingLoopState {
  TrainingLoopState(const std::filesystem::path& ckpt, long first_step)
      : log_csv(ckpt / "train_log.csv"), val_csv(ckpt / "validation.csv") {
    std::filesystem::create_directories(ckpt);
    summary.first_step = first_step;
  }
  // Seconds since this run started.
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
  const StopOnSignal stop;
  const std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  const std::filesystem::path log_csv;  // One line every few steps: the losses.
  const std::filesystem::path val_csv;  // One line per validation.
  std::vector<double> losses;
  Summary summary;
};

// True when the loop must stop before its next step: SIGINT/SIGTERM, or max_minutes (> 0)
// of wall time spent.
inline bool TrainingMustStop(const StopOnSignal& stop, double max_minutes, double elapsed_seconds) {
  return stop.requested() || (max_minutes > 0 && elapsed_seconds > 60 * max_minutes);
}

// Checkpoints `model` at `step` into `ckpt` (SaveTrainCheckpoint), its info carrying the
// step and the training wall time (`seconds()`, asked once for the info, once for the state).
template <class Model>
void SaveTrainingCheckpoint(Model& model, const std::filesystem::path& ckpt, torch::optim::Optimizer& optimizer,
                            long step, const std::function<double()>& seconds) {
  model.mutable_info().steps = step;
  model.mutable_info().training_seconds = seconds();
  SaveTrainCheckpoint(
      ckpt, [&](const std::filesystem::path& yaml) { model.Save(yaml); return model.weights_id(); },
      optimizer, step, seconds());
}

// After step `step` (0-based) has run: the checkpoint every o.checkpoint_every steps and
// the validation every o.validate_every steps (> 0), except after the last one (that is
// FinishTraining's).
template <class Options>
void CheckpointAndValidate(const Options& o, long step, const std::function<void(long)>& save,
                           const std::function<void(long)>& validate) {
  if ((step + 1) % o.checkpoint_every == 0) save(step + 1);
  if (o.validate_every > 0 && (step + 1) % o.validate_every == 0 && step + 1 < o.steps) validate(step + 1);
}

// After the last step (`step`): the steps' progress line finished, the last checkpoint
// (save), the validation of that step
// unless it was just validated (validate), the model file o.output (in eval mode), and the
// summary: steps, wall seconds (elapsed()), model path, and the mean loss of the first and
// of the last ten steps of this run (`losses`: one total a step).
template <class Model, class Options, class Summary>
void FinishTraining(const Options& o, long step, Progress& progress, Model& model, const std::vector<double>& losses,
                    const std::function<void(long)>& save, const std::function<void(long)>& validate,
                    const std::function<double()>& elapsed, Summary* summary) {
  progress.Finish();
  save(step);
  if (summary->validation.empty() || summary->validation.back().step != step) validate(step);
  model.holder().net->eval();
  model.Save(o.output);
  summary->steps = step;
  summary->seconds = elapsed();
  summary->model = o.output;
  const size_t k = std::min<size_t>(10, losses.size());
  for (size_t i = 0; i < k; ++i) {
    summary->first_loss += losses[i] / k;
    summary->last_loss += losses[losses.size() - k + i] / k;
  }
}

}  // namespace janus::experiments
