// janus train features on the tiny scene for a few seconds: the loss falls, the model and
// checkpoint load, a resumed run continues where it stopped, the learned backend is
// thread-count independent, and a truncated or mismatched model is a clear InputError.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "experiments/dense_loss.h"
#include "experiments/frame_loss.h"
#include "experiments/half_mean_loss.h"
#include "experiments/keypoint_loss.h"
#include "experiments/train_common.h"
#include "experiments/train_features.h"
#include "matcher/feature_extractor.h"
#include "matcher/learned_features.h"
#include "matcher/learned_model.h"
#include "matcher/learned_net.h"
#include "matcher/torch_model_file.h"
#include "matcher/parallel.h"
#include "tests/experiments/tiny_sweep.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using testing_util::RunJanus;
using testing_util::TempDir;

LearnedModelInfo TinyModel() { return testing_util::TinyLearnedModel(); }

TrainFeaturesOptions TinyTraining(const fs::path& dataset, const fs::path& out) {
  TrainFeaturesOptions o;
  o.datasets = {dataset};
  o.output = out / "tiny-model.yaml";
  o.model = TinyModel();
  o.pairs_per_step = 4;
  o.correspondences_per_pair = 32;
  o.min_correspondences = 8;
  o.min_place_separation_m = 0;  // The tiny route is 100 m long.
  o.augment = false;
  o.learning_rate = 3e-3;
  o.steps = 40;
  o.checkpoint_every = 10;
  o.validate_every = 0;
  o.threads = 2;
  o.seed = 11;
  return o;
}

// A run's train_log.csv: the header line and each row's numbers.
std::vector<std::vector<double>> ReadTrainLog(const fs::path& ckpt, std::string* header) {
  std::ifstream log(ckpt / "train_log.csv");
  std::getline(log, *header);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(log, line);) {
    std::vector<double> v;
    std::stringstream fields(line);
    for (std::string f; std::getline(fields, f, ',');) v.push_back(std::stod(f));
    rows.push_back(v);
  }
  return rows;
}

// Trains `o`; every one of its steps must run.
TrainSummary TrainEveryStep(const TrainFeaturesOptions& o) {
  const TrainSummary s = TrainFeatures(o);
  EXPECT_EQ(s.steps, o.steps) << o.output;
  return s;
}

// Trains `o` (every one of its steps must run) and reads its training log.
std::vector<std::vector<double>> TrainAndReadLog(const TrainFeaturesOptions& o, std::string* header) {
  TrainEveryStep(o);
  return ReadTrainLog(fs::path(o.output).replace_extension(".ckpt"), header);
}

// The columns every training log starts with.
constexpr char kCommonLogColumns[] =
    "step,dense_infonce,place_infonce,learning_rate,seconds,dense_mass_on_target,dense_mass_on_target_frame";
constexpr size_t kCommonLogColumnCount = 7;

// A column a loss adds to the training log, and the range [low, high] its values lie in.
struct LogColumn {
  std::string name;
  double low, high;
};

constexpr double kInf = std::numeric_limits<double>::infinity();

// The keypoint frame loss's columns: a cross-entropy (above 0), the share of views whose own
// pair ranks first, and a difference of cosines.
const std::vector<LogColumn> kKeypointFrameColumns = {{"keypoint_frame_infonce", 1e-12, kInf},
                                                      {"keypoint_frame_own_pair_first_share", 0, 1},
                                                      {"keypoint_frame_cosine_margin", -2, 2}};

// Trains `o` (every one of its steps must run) and checks its training log: the common
// columns, then `extra` in that order; every row as long as the header and each of its
// extra values within the column's range. Returns the rows.
std::vector<std::vector<double>> TrainAndCheckLog(const TrainFeaturesOptions& o, const std::vector<LogColumn>& extra) {
  std::string header, expected = kCommonLogColumns;
  for (const LogColumn& c : extra) expected += "," + c.name;
  const auto rows = TrainAndReadLog(o, &header);
  EXPECT_EQ(header, expected);
  for (const std::vector<double>& row : rows) {
    EXPECT_EQ(row.size(), kCommonLogColumnCount + extra.size());
    for (size_t i = 0; i < extra.size() && kCommonLogColumnCount + i < row.size(); ++i) {
      EXPECT_GE(row[kCommonLogColumnCount + i], extra[i].low) << extra[i].name;
      EXPECT_LE(row[kCommonLogColumnCount + i], extra[i].high) << extra[i].name;
    }
  }
  return rows;
}

// The mean absolute difference of two models' tensors of one frame of the tiny dataset: a
// loss that trains the weights makes the run with it end elsewhere than the run without.
double MeanTensorDifference(const fs::path& dataset, const fs::path& model_a, const fs::path& model_b) {
  const cv::Mat img = janus::Dataset::Open(dataset).ReadRgb("forward_summer", "front", 3);
  const DenseTensor a = LearnedModel::Load(model_a)->Extract(img);
  const DenseTensor b = LearnedModel::Load(model_b)->Extract(img);
  double diff = 0;
  for (size_t i = 0; i < a.data.size(); ++i) diff += std::abs(a.data[i] - b.data[i]);
  return diff / static_cast<double>(a.data.size());
}

// Each breaker makes `o` out of range: Check must refuse it.
void ExpectEachRefused(const TrainFeaturesOptions& o,
                       const std::vector<std::function<void(TrainFeaturesOptions&)>>& breakers) {
  for (size_t i = 0; i < breakers.size(); ++i) {
    TrainFeaturesOptions bad = o;
    breakers[i](bad);
    EXPECT_THROW(bad.Check(), InputError) << "breaker " << i;
  }
}

class TrainFeaturesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir();
    testing_util::GenerateTinyDataset(Dataset());
    summary_ = new TrainSummary(TrainFeatures(TinyTraining(Dataset(), tmp_->path() / "run")));
  }
  static void TearDownTestSuite() {
    delete summary_;
    delete tmp_;
  }
  static fs::path Dataset() { return tmp_->path() / "tiny"; }
  // The tiny training of the global branch `head` alone (--global-only) on top of the
  // suite's trained tensor (--init-from), written under `name`.
  static TrainFeaturesOptions GlobalBranchTraining(const std::string& name, const std::string& head) {
    TrainFeaturesOptions o = TinyTraining(Dataset(), tmp_->path() / name);
    o.init_from = {summary_->model};
    o.model.global_head = head;
    o.model.global_widths = {8, 16, 16, 32};
    o.global_only = true;
    return o;
  }
  // The tiny training of the keypoint frame loss with near negatives (frame.negatives, 3, of
  // each B's view, 20-80 m from A: the tiny route is 100 m long) on top of the suite's trained
  // tensor, 25 steps, written to `out`.
  static TrainFeaturesOptions KeypointFrameTraining(const fs::path& out) {
    TrainFeaturesOptions o = TinyTraining(Dataset(), out);
    o.init_from = {summary_->model};
    o.keypoint.frame_weight = 1;
    o.keypoint.frame_near_negatives = true;
    o.frame.negative_min_m = 20;
    o.frame.negative_max_m = 80;
    o.steps = 25;
    return o;
  }
  static TempDir* tmp_;
  static TrainSummary* summary_;
};
TempDir* TrainFeaturesTest::tmp_ = nullptr;
TrainSummary* TrainFeaturesTest::summary_ = nullptr;

TEST_F(TrainFeaturesTest, LossFallsAndTheModelLoads) {
  EXPECT_EQ(summary_->steps, 40);
  EXPECT_FALSE(summary_->interrupted);
  // Mean of the last 10 steps against the first 10: the dense InfoNCE starts near
  // log(4 * 80 cells) = 5.8; 40 steps on one tiny world must bring it clearly down.
  EXPECT_GT(summary_->first_loss, 5.0);
  EXPECT_LT(summary_->last_loss, summary_->first_loss - 0.5)
      << "first " << summary_->first_loss << " last " << summary_->last_loss;
  const auto model = LearnedModel::Load(summary_->model);
  EXPECT_EQ(model->info().steps, 40);
  EXPECT_EQ(model->info().channels, 32);
  const cv::Mat img = janus::Dataset::Open(Dataset()).ReadRgb("forward_summer", "front", 3);
  const DenseTensor t = model->Extract(img);
  EXPECT_EQ(t.rows, 8);
  EXPECT_EQ(t.cols, 10);
  EXPECT_EQ(t.channels, 32);
  const std::vector<float> g = model->Global(t.View());
  ASSERT_EQ(g.size(), 16u);
  double n = 0;
  for (float x : g) n += x * x;
  EXPECT_NEAR(n, 1.0, 1e-5);
  // The checkpoint holds a loadable model of the same step.
  EXPECT_EQ(LearnedModel::Load(tmp_->path() / "run" / "tiny-model.ckpt" / "model.yaml")->info().steps, 40);
  std::string header;
  const auto rows = ReadTrainLog(tmp_->path() / "run" / "tiny-model.ckpt", &header);
  EXPECT_EQ(header, kCommonLogColumns);
  // The dense softmax's mean mass on the target cell: at least exp(-dense InfoNCE), the mean
  // of the log masses (Jensen), and within the mass on the target's frame, at most 1.
  // Measured over steps 1-25 (seed 11, 2 threads): 0.0056 on the cell (uniform 1 / 320) and
  // 0.250 on its frame (uniform 1 / 4: from scratch the tiny tensor does not yet tell places).
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_EQ(rows[0].size(), 7u);
  EXPECT_GE(rows[0][5], std::exp(-rows[0][1]) - 1e-6) << "dense InfoNCE " << rows[0][1];
  EXPECT_LT(rows[0][5], rows[0][6]);
  EXPECT_LE(rows[0][6], 1 + 1e-6);
}

TEST_F(TrainFeaturesTest, GlobalBranchTrainsAloneOnTopOfATrainedTensor) {
  // --init-from the trained tiny model, --global-head image_halves --global-only: the place
  // loss falls, the dense tensor stays exactly the initial model's, and the head gives
  // mirrored-halves descriptors of the image.
  TrainFeaturesOptions o = GlobalBranchTraining("global", "image_halves");
  o.global_temperature = 0.1;
  o.steps = 40;
  const TrainSummary s = TrainFeatures(o);
  // Place InfoNCE over 4 pairs (ln 4 = 1.39): measured 1.57 over the first 10 steps and 1.39
  // over the last 10 (seed 11, 2 threads; the tiny route's 4 places overlap, so it cannot go
  // much lower). The drop must be there.
  EXPECT_GT(s.first_loss, 1.45) << "last " << s.last_loss;
  EXPECT_LT(s.last_loss, s.first_loss - 0.1) << "first " << s.first_loss << " last " << s.last_loss;
  const auto before = LearnedModel::Load(summary_->model);
  const auto after = LearnedModel::Load(s.model);
  EXPECT_TRUE(after->GlobalFromImage());
  const cv::Mat img = janus::Dataset::Open(Dataset()).ReadRgb("forward_summer", "front", 5);
  const DenseTensor t0 = before->Extract(img), t1 = after->Extract(img);
  ASSERT_EQ(t0.data.size(), t1.data.size());
  EXPECT_EQ(0, std::memcmp(t0.data.data(), t1.data.data(), t0.data.size() * sizeof(float)));
  const std::vector<float> g = after->GlobalOfImage(img);
  ASSERT_EQ(g.size(), 16u);
  double left = 0, right = 0;
  for (int i = 0; i < 8; ++i) left += g[i] * g[i], right += g[8 + i] * g[8 + i];
  EXPECT_NEAR(left, 0.5, 1e-5);  // Each half unit length, scaled by 1/sqrt(2).
  EXPECT_NEAR(right, 0.5, 1e-5);
  EXPECT_THROW(after->Global(t1.View()), InputError);
  EXPECT_THROW(before->GlobalOfImage(img), InputError);
  // Front and rear cameras of one forward traverse look opposite ways; two front cameras do
  // not. Exchanged halves are the same numbers in the other order.
  const janus::Dataset ds = janus::Dataset::Open(Dataset());
  EXPECT_TRUE(CamerasLookOpposite(ds, "forward_summer", "front", ds, "forward_summer", "rear"));
  EXPECT_FALSE(CamerasLookOpposite(ds, "forward_summer", "front", ds, "forward_summer", "front"));
  EXPECT_TRUE(CamerasLookOpposite(ds, "forward_summer", "front", ds, "backward_night", "front"));
  EXPECT_FALSE(CamerasLookOpposite(ds, "forward_summer", "front", ds, "backward_night", "rear"));
  MatchTraverse mt;
  mt.name = "tiny";
  mt.dataset = &ds;
  mt.traverse = "forward_summer";
  mt.camera = "front";
  mt.tensors.resize(6);  // Only the count matters for the image head.
  const GlobalDescriptors plain = LearnedGlobalDescriptors(*after, mt, 1, false);
  const GlobalDescriptors exchanged = LearnedGlobalDescriptors(*after, mt, 2, true);
  ASSERT_EQ(plain.rows.rows(), 6);
  for (int d = 0; d < 16; ++d) {
    EXPECT_EQ(plain.rows(5, d), g[d]);
    EXPECT_EQ(exchanged.rows(5, d), g[(d + 8) % 16]);
  }
  // --global-only needs the image_halves head.
  ExpectEachRefused(o, {[](TrainFeaturesOptions& b) { b.model.global_head = "tensor_mean"; }});
}

TEST_F(TrainFeaturesTest, HardNegativesFromTheBankEnterThePlaceLoss) {
  // The branch as in GlobalBranchTrainsAloneOnTopOfATrainedTensor (but centred by the
  // running mean of the batches, global_cell_norm running_mean), with 2 hard negatives per
  // pair mined from the bank of all tiny frames (> 30 m from A; the route is 100 m): A -> B
  // then picks among 4 + 8 candidates, so the first steps' loss lies above the 4-way one
  // (seed 11, 2 threads: without negatives 1.57 over the first 10 steps; with them measured
  // 2.38 over the first 10 and 1.94 over the last 10), and training still lowers it.
  TrainFeaturesOptions o = GlobalBranchTraining("hard", "image_halves");
  o.model.global_cell_norm = "running_mean";
  o.hard_negatives.count = 2;
  o.hard_negatives.distance_m = 30;
  o.bank_every = 20;
  o.steps = 40;
  const TrainSummary s = TrainEveryStep(o);
  EXPECT_GT(s.first_loss, 1.9) << "last " << s.last_loss;
  EXPECT_LT(s.last_loss, s.first_loss - 0.1) << "first " << s.first_loss << " last " << s.last_loss;
  // The running mean is part of the model: it was learned (not zero) and a reloaded model
  // gives the same descriptor.
  const auto model = LearnedModel::Load(s.model);
  EXPECT_TRUE(model->GlobalFromImage());
  EXPECT_EQ(model->info().global_cell_norm, "running_mean");
  const torch::Tensor centre = model->holder().net->gcentre;
  ASSERT_TRUE(centre.defined());
  EXPECT_GT(centre.abs().sum().item<double>(), 1e-3);
  const cv::Mat img = janus::Dataset::Open(Dataset()).ReadRgb("forward_summer", "front", 5);
  EXPECT_EQ(model->GlobalOfImage(img), LearnedModel::Load(s.model)->GlobalOfImage(img));
  // An unknown centring is refused; hard negatives need the image_halves head; a negative
  // count is refused.
  ExpectEachRefused(o, {[](TrainFeaturesOptions& b) { b.model.global_cell_norm = "batch"; },
                        [](TrainFeaturesOptions& b) {
                          b.global_only = false;
                          b.model.global_head = "tensor_mean";
                        },
                        [](TrainFeaturesOptions& b) { b.hard_negatives.count = -1; }});
}

// Mean pooling weight (softplus of the branch's logits) of an image_halves model on the
// cells of the tiny scene's frames that are mostly near building (GT labels, depth < 30 m),
// divided by the mean weight on the cells with none.
double NearBuildingWeightRatio(const LearnedModel& model, const fs::path& dataset) {
  const janus::Dataset ds = janus::Dataset::Open(dataset);
  double near_sum = 0, far_sum = 0;
  long near_n = 0, far_n = 0;
  for (int f = 0; f < 12; ++f) {
    const cv::Mat rgb = ds.ReadRgb("forward_summer", "front", f);
    const cv::Mat labels = ds.ReadLabels("forward_summer", "front", f);
    const cv::Mat depth = ds.ReadDepth("forward_summer", "front", f);
    torch::Tensor logits;
    {
      torch::NoGradGuard no_grad;
      model.holder().net->GlobalOfImage(ImagesToInput({rgb}, model.info()), &logits);
    }
    const long rows = logits.size(2), cols = logits.size(3);
    cv::Mat mask = (labels == kBuilding) & (depth > 0) & (depth < 30), share;
    mask.convertTo(mask, CV_32FC1, 1.0 / 255.0);
    cv::resize(mask, share, cv::Size(static_cast<int>(cols), static_cast<int>(rows)), 0, 0, cv::INTER_AREA);
    // image_halves pools with softplus of the logits, facade_colour with their sigmoid.
    const torch::Tensor w =
        (model.info().global_head == "facade_colour" ? torch::sigmoid(logits) : torch::softplus(logits))[0][0];
    for (long y = 0; y < rows; ++y)
      for (long x = 0; x < cols; ++x) {
        const float s = share.at<float>(static_cast<int>(y), static_cast<int>(x));
        const double v = w[y][x].item<double>();
        if (s > 0.5) near_sum += v, ++near_n;
        if (s == 0) far_sum += v, ++far_n;
      }
  }
  EXPECT_GT(near_n, 0) << "no cell of the tiny frames is mostly near building";
  EXPECT_GT(far_n, 0);
  return (near_sum / std::max(1L, near_n)) / (far_sum / std::max(1L, far_n) + 1e-12);
}

TEST_F(TrainFeaturesTest, AttentionLossTeachesTheBranchToLookAtNearBuildings) {
  // The image_halves branch trained alone for 100 steps, once with the attention loss
  // (weight 5: pooling weights toward the share of near-building pixels per cell, from GT
  // labels and depth) and once without: with it the cells that are mostly near building
  // must weigh clearly more than the cells with none, and more than without it (measured
  // seed 11, 2 threads: ratio 2.92 with attention, 1.18 without; 1.79 after 40 steps).
  TrainFeaturesOptions o = GlobalBranchTraining("attention", "image_halves");
  o.model.global_cell_norm = "running_mean";
  o.steps = 100;
  TrainFeaturesOptions plain = o;
  plain.output = tmp_->path() / "attention-off" / "tiny-model.yaml";
  o.attention.weight = 5;  // The tiny run is short: the attention loss weighs more than in real training.
  const auto with = LearnedModel::Load(TrainFeatures(o).model);
  const auto without = LearnedModel::Load(TrainFeatures(plain).model);
  const double r_with = NearBuildingWeightRatio(*with, Dataset());
  const double r_without = NearBuildingWeightRatio(*without, Dataset());
  // --attention-teacher: the branch pools with the GT targets in training; its weights
  // learn them from the attention loss alone (measured 2.80).
  TrainFeaturesOptions taught = o;
  taught.output = tmp_->path() / "attention-teacher" / "tiny-model.yaml";
  taught.attention.teacher = true;
  const double r_taught = NearBuildingWeightRatio(*LearnedModel::Load(TrainFeatures(taught).model), Dataset());
  std::printf("near-building / elsewhere pooling weight: with attention %.2f, without %.2f, teacher %.2f\n",
              r_with, r_without, r_taught);
  EXPECT_GT(r_with, 2.0);
  EXPECT_GT(r_with, 1.5 * r_without);
  EXPECT_GT(r_taught, 2.0);
  // Attention supervises the image_halves branch only; a negative weight or depth is refused.
  ExpectEachRefused(o, {[](TrainFeaturesOptions& b) {
                          b.global_only = false;
                          b.model.global_head = "tensor_mean";
                        },
                        [](TrainFeaturesOptions& b) { b.attention.weight = -1; },
                        [](TrainFeaturesOptions& b) { b.attention.depth_m = 0; }});
  // The teacher needs the attention targets.
  ExpectEachRefused(plain, {[](TrainFeaturesOptions& b) { b.attention.teacher = true; }});
}

// The facade_colour histograms of an image computed independently with OpenCV: the image as
// the net sees it (resized to the input, then halved by 2x2 averages), HSV of its [0, 1]
// pixels, per half the 16 hue x 4 saturation histogram weighted by the cell probabilities
// `cell` (bilinear to the pixels). Both halves' histograms (each sums to 1), left then right.
std::vector<double> FacadeColourHistograms(const LearnedModelInfo& info, const cv::Mat& bgr, const cv::Mat& cell) {
  cv::Mat input, small, rgb_float, hsv, weight;
  cv::resize(bgr, input, cv::Size(info.input_width, info.input_height), 0, 0, cv::INTER_AREA);
  input.convertTo(rgb_float, CV_32FC3, 1.0 / 255.0);
  cv::resize(rgb_float, small, cv::Size(info.input_width / 2, info.input_height / 2), 0, 0, cv::INTER_AREA);
  cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);  // Float: H in [0, 360), S in [0, 1].
  cv::resize(cell, weight, small.size(), 0, 0, cv::INTER_LINEAR);  // Half-pixel centres, as align_corners false.
  std::vector<double> h(128, 0.0);
  const int half = small.cols / 2;
  double total[2] = {0, 0};
  for (int y = 0; y < small.rows; ++y)
    for (int x = 0; x < small.cols; ++x) {
      const int side = x < half ? 0 : 1;
      const cv::Vec3f v = hsv.at<cv::Vec3f>(y, x);
      const int hb = std::clamp(static_cast<int>(v[0] / 360.0 * 16), 0, 15);
      const int sb = std::clamp(static_cast<int>(v[1] * 4), 0, 3);
      const double w = weight.at<float>(y, x);
      h[side * 64 + hb * 4 + sb] += w;
      total[side] += w;
    }
  for (int i = 0; i < 128; ++i) h[i] /= total[i / 64];
  return h;
}

// Per half, the L1 distance between the histograms a facade_colour descriptor encodes (twice
// its square: it is [sqrt(left), sqrt(right)] / sqrt(2)) and `expected`.
std::array<double, 2> HistogramL1(const torch::Tensor& descriptor, const std::vector<double>& expected) {
  std::array<double, 2> l1 = {0, 0};
  const torch::Tensor g = descriptor.contiguous();
  for (int i = 0; i < 128; ++i) {
    const double v = g[i].item<double>();
    l1[i / 64] += std::abs(2.0 * v * v - expected[i]);
  }
  return l1;
}

TEST_F(TrainFeaturesTest, FacadeColourHeadIsTheColourHistogramOfWhereItLearnedTheNearFacadesAre) {
  // The facade_colour branch trained alone (v1-like tensor from the suite's run), with the
  // attention loss only (no place loss): its cell probabilities must single out the cells
  // that are mostly near building (measured seed 11, 2 threads: see the printout), and its
  // descriptor must be the colour histogram an independent OpenCV computation gives.
  TrainFeaturesOptions o = GlobalBranchTraining("facade-colour", "facade_colour");
  o.model.global_dims = 128;
  o.global_weight = 0;
  o.attention.weight = 1;
  o.steps = 60;
  const auto model = LearnedModel::Load(TrainFeatures(o).model);
  EXPECT_TRUE(model->GlobalFromImage());
  const double ratio = NearBuildingWeightRatio(*model, Dataset());
  std::printf("facade_colour: near-building / elsewhere cell probability %.2f\n", ratio);
  EXPECT_GT(ratio, 2.0);

  const janus::Dataset ds = janus::Dataset::Open(Dataset());
  for (int f : {0, 7}) {
    const cv::Mat bgr = ds.ReadRgb("forward_summer", "front", f);
    const std::vector<float> g = model->GlobalOfImage(bgr);
    ASSERT_EQ(g.size(), 128u);
    torch::NoGradGuard no_grad;
    const torch::Tensor input = ImagesToInput({bgr}, model->info());
    torch::Tensor logits;
    const torch::Tensor learned = model->holder().net->GlobalOfImage(input, &logits)[0];
    cv::Mat cell(static_cast<int>(logits.size(2)), static_cast<int>(logits.size(3)), CV_32FC1);
    const torch::Tensor p = torch::sigmoid(logits)[0][0].contiguous();
    std::memcpy(cell.ptr<float>(), p.data_ptr<float>(), sizeof(float) * p.numel());
    const torch::Tensor ones = torch::ones_like(logits);
    const torch::Tensor uniform = model->holder().net->GlobalOfImage(input, nullptr, &ones)[0];
    const auto l1 = HistogramL1(learned, FacadeColourHistograms(model->info(), bgr, cell));
    const auto l1_uniform = HistogramL1(uniform, FacadeColourHistograms(model->info(), bgr, cv::Mat::ones(cell.size(), CV_32FC1)));
    std::printf("frame %d: L1 to OpenCV's histograms, learned weights %.4f %.4f, uniform %.4f %.4f\n", f, l1[0], l1[1],
                l1_uniform[0], l1_uniform[1]);
    // Tolerance: an 8-bit pixel of low saturation has a hue on a multiple of 60 / (max - min)
    // degrees, often exactly on a bin boundary (180, 202.5, 225), which float rounding puts
    // on either side in the two computations (measured 0.009-0.025 per half, all of it in
    // such bins); a wrong hue, saturation, weighting or half would be off by far more.
    for (int side = 0; side < 2; ++side) {
      EXPECT_LT(l1[side], 0.05) << "frame " << f << " half " << side;
      EXPECT_LT(l1_uniform[side], 0.05) << "frame " << f << " half " << side;
    }
  }
  // global_tensor_weight 0.5: the same branch beside the tensor_mean head of the suite's
  // model (both copied by --init-from, one step of the branch): the descriptor is
  // [sqrt(0.5) colour, sqrt(0.5) tensor_mean], the tensor part exactly the first model's
  // descriptor, and exchanging halves touches the colour part only.
  TrainFeaturesOptions fused = o;
  fused.output = tmp_->path() / "facade-colour-fused" / "tiny-model.yaml";
  fused.init_from = {summary_->model, o.output};
  fused.model.global_tensor_weight = 0.5;
  fused.model.colour_min_luminance = 0.01;  // Below every tiny frame: written, read back, no effect here.
  fused.model.descriptor_pooling = 3;  // The matcher's tensor only: written, read back.
  fused.model.global_dims = 128 + TinyModel().global_dims;
  fused.steps = 1;
  const auto fused_model = LearnedModel::Load(TrainFeatures(fused).model);
  EXPECT_EQ(fused_model->info().colour_min_luminance, 0.01);
  EXPECT_EQ(fused_model->info().descriptor_pooling, 3);
  const auto tensor_model = LearnedModel::Load(summary_->model);
  {
    const cv::Mat bgr = ds.ReadRgb("forward_summer", "front", 3);
    std::vector<float> g = fused_model->GlobalOfImage(bgr);
    ASSERT_EQ(g.size(), static_cast<size_t>(fused.model.global_dims));
    const std::vector<float> t = tensor_model->Global(tensor_model->Extract(bgr).View());
    torch::NoGradGuard no_grad;
    const torch::Tensor colour = fused_model->holder().net->GlobalOfImage(ImagesToInput({bgr}, fused_model->info()))[0];
    double norm = 0;
    for (size_t i = 0; i < g.size(); ++i) norm += g[i] * g[i];
    EXPECT_NEAR(norm, 1.0, 1e-5);
    for (int i = 0; i < 128; ++i) EXPECT_NEAR(g[i], std::sqrt(0.5) * colour[i].item<float>(), 1e-6) << i;
    for (size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(g[128 + i], std::sqrt(0.5) * t[i], 1e-5) << i;
    // Given the image's tensor (what the pipeline does: it has them) the tensor part is not
    // recomputed; the result is the same (float rounding of the strided copy aside).
    const DenseTensor fused_tensor = fused_model->Extract(bgr);
    const TensorView view = fused_tensor.View();
    const std::vector<float> from_tensor = fused_model->GlobalOfImage(bgr, &view);
    ASSERT_EQ(from_tensor.size(), g.size());
    for (size_t i = 0; i < g.size(); ++i) EXPECT_NEAR(from_tensor[i], g[i], 1e-6) << i;
    const std::vector<float> before = g;
    fused_model->ExchangeHalves(g.data());
    for (int i = 0; i < 64; ++i) {
      EXPECT_EQ(g[i], before[64 + i]);
      EXPECT_EQ(g[64 + i], before[i]);
    }
    for (size_t i = 128; i < g.size(); ++i) EXPECT_EQ(g[i], before[i]);
  }
  // Refused for the fused head: no room for the tensor part; a weight of 1 (then there is
  // no colour: use tensor_mean); and a tensor part that no loss of this run trains unless
  // it comes from --init-from and stays frozen (--global-only).
  ExpectEachRefused(fused, {[](TrainFeaturesOptions& b) { b.model.global_dims = 128; },
                            [](TrainFeaturesOptions& b) { b.model.global_tensor_weight = 1; },
                            [](TrainFeaturesOptions& b) { b.init_from.clear(); },
                            [](TrainFeaturesOptions& b) { b.global_only = false; }});
  EXPECT_NO_THROW(fused.Check());

  // The weight belongs to facade_colour. The histogram has 2 x 64 bins: any other length is
  // refused, as is --global-only with nothing to train.
  ExpectEachRefused(o, {[](TrainFeaturesOptions& b) {
                          b.model.global_head = "image_halves";
                          b.model.global_dims = 128;
                          b.model.global_tensor_weight = 0.5;
                        },
                        [](TrainFeaturesOptions& b) { b.model.global_dims = 64; },
                        [](TrainFeaturesOptions& b) { b.attention.weight = 0; }});
}

// Without its colour part the augmentation keeps a grey image grey (the channels' means agree
// to within the noise: 64 x 64 pixels of noise sigma at most 0.03 x 255 average to about 0.1)
// and draws the same numbers, so the rest of a run's stream is that of the colour run. With
// it, the tint moves the channels apart: by 2 or more of 255 in most of 20 seeds (measured:
// 20 of 20).
TEST(AugmentPhotometric, WithoutColourKeepsGreyGreyAndDrawsTheSameNumbers) {
  const cv::Mat grey(64, 64, CV_8UC3, cv::Scalar(128, 128, 128));
  int tinted = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Rng with_colour(seed), without_colour(seed);
    const cv::Scalar c = cv::mean(AugmentPhotometric(grey, with_colour, true));
    const cv::Scalar n = cv::mean(AugmentPhotometric(grey, without_colour, false));
    EXPECT_EQ(with_colour.Next(), without_colour.Next()) << "seed " << seed;
    EXPECT_NEAR(n[0], n[2], 0.5) << "seed " << seed;
    EXPECT_NEAR(n[1], n[2], 0.5) << "seed " << seed;
    if (std::max({std::abs(c[0] - c[1]), std::abs(c[1] - c[2]), std::abs(c[0] - c[2])}) >= 2) ++tinted;
  }
  std::printf("tinted with colour: %d of 20 seeds\n", tinted);
  EXPECT_GE(tinted, 15);
}

TEST(DenseLoss, NearTargetMaskLeavesOutTheTargetsNeighboursInItsOwnFrameOnly) {
  // A frame of 3 x 4 cells at bank index 12 of a 36-cell bank (the batch's second of three B's).
  // Targets: cell 5 (row 1, column 1: 8 neighbours), cell 0 (a corner: 3), cell 11 (row 2,
  // column 3, the opposite corner: 3).
  const torch::Tensor m = NearTargetMask({5, 0, 11}, 3, 4, 1, 12, 36);
  ASSERT_EQ(m.sizes(), (std::vector<int64_t>{3, 36}));
  const std::vector<std::vector<int>> expected = {{0, 1, 2, 4, 6, 8, 9, 10}, {1, 4, 5}, {6, 7, 10}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 36; ++j) {
      const bool in = j >= 12 && j < 24 &&
                      std::find(expected[i].begin(), expected[i].end(), j - 12) != expected[i].end();
      EXPECT_EQ(m[i][j].item<bool>(), in) << "target " << i << ", bank cell " << j;
    }
  // Radius 2 around cell 5 covers the whole 3 x 4 frame but the target; radius 0 nothing.
  EXPECT_EQ(NearTargetMask({5}, 3, 4, 2, 12, 36).sum().item<long>(), 11);
  EXPECT_EQ(NearTargetMask({5, 0}, 3, 4, 0, 12, 36).sum().item<long>(), 0);
}

TEST_F(TrainFeaturesTest, DenseExcludeRadiusTakesTheTargetsNeighboursOutOfTheNegatives) {
  // One step from the suite's trained tensor, the same batch (sampling is seeded by seed and
  // step): leaving out the 3 x 3 cells around each target (radius 1) takes negatives out of
  // the dense softmax, and neighbouring cells of a trained tensor are alike, so the first loss
  // falls (measured, seed 11, 2 threads: 6.4905 -> 6.4462, the place loss the same in both).
  // Out-of-range radii are refused.
  TrainFeaturesOptions o = TinyTraining(Dataset(), tmp_->path() / "exclude0");
  o.init_from = {summary_->model};
  o.steps = 1;
  o.checkpoint_every = 1;
  TrainFeaturesOptions near = o;
  near.output = tmp_->path() / "exclude1" / "tiny-model.yaml";
  near.dense_exclude_radius = 1;
  const TrainSummary all = TrainFeatures(o), excluded = TrainFeatures(near);
  EXPECT_LT(excluded.first_loss, all.first_loss - 0.02) << all.first_loss << " -> " << excluded.first_loss;
  ExpectEachRefused(o, {[](TrainFeaturesOptions& b) { b.dense_exclude_radius = -1; },
                        [](TrainFeaturesOptions& b) { b.dense_exclude_radius = 5; }});
}

TEST(FrameLoss, NearCellsAreTheCellsWhoseCentreIsCloserThanTheThreshold) {
  // 2 x 3 cells of 16 px; the centre pixels (8 + 16 r, 8 + 16 c) carry the depths, the rest 99.
  cv::Mat depth(32, 48, CV_32FC1, cv::Scalar(99));
  const float centre[2][3] = {{5, 29.9f, 30}, {std::nanf(""), 1, 2}};
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) depth.at<float>(8 + 16 * r, 8 + 16 * c) = centre[r][c];
  EXPECT_EQ(NearCells(depth, 16, false, 30), (std::vector<uint8_t>{1, 1, 0, 0, 1, 1}));
  EXPECT_EQ(NearCells(depth, 16, true, 30), (std::vector<uint8_t>{0, 1, 1, 1, 1, 0}));  // Columns mirrored.
  // Fewer than 4 near cells (threshold 2: only the 1 m cell): every cell with a finite positive depth.
  EXPECT_EQ(NearCells(depth, 16, false, 2), (std::vector<uint8_t>{1, 1, 1, 0, 1, 1}));
  depth.at<float>(8, 8) = depth.at<float>(8, 24) = depth.at<float>(8, 40) = -1;
  depth.at<float>(24, 24) = std::numeric_limits<float>::infinity();
  // One finite positive cell left (2 m): every cell.
  EXPECT_EQ(NearCells(depth, 16, false, 30), std::vector<uint8_t>(6, 1));
}

TEST(FrameLoss, IsTheCrossEntropyOfMeanBestCosinesOverTheValidFrames) {
  // P = 2 queries, 2 cells each, C = 3; references B_0, B_1 and one negative N, 2 cells each.
  // A_0's cells e0, e1; B_0 holds e0 and e1 (score 1); B_1 holds e2 twice (score 0); N holds
  // e0 at a near cell and e1 at a cell that is not near (score (1 + 0) / 2 = 0.5).
  // A_1's cells e2, e2: B_1 scores 1, B_0 0, N 0.
  auto e = [](int i) { torch::Tensor v = torch::zeros({3}); v[i] = 1; return v; };
  const torch::Tensor desc = torch::stack({torch::stack({e(0), e(1)}), torch::stack({e(2), e(2)}),    // A_0, A_1
                                           torch::stack({e(0), e(1)}), torch::stack({e(2), e(2)}),    // B_0, B_1
                                           torch::stack({e(0), e(1)})})                                // N
                                 .requires_grad_(true);
  FrameBatch batch;
  batch.negatives = 1;
  batch.near = torch::tensor({1, 1, 1, 1, 1, 0}, torch::kBool).view({3, 2});
  batch.valid = torch::ones({2, 3}, torch::kBool);
  const double t = 0.5;
  auto expected = [&](std::vector<double> scores, std::vector<bool> valid) {
    double z = 0;
    for (size_t i = 0; i < scores.size(); ++i)
      if (valid[i]) z += std::exp(scores[i] / t);
    return -(scores[0] / t - std::log(z));  // Column 0 is the row's positive here.
  };
  // Row 0: positive B_0 (1) against B_1 (0) and N (0.5); row 1: positive B_1 (1) against B_0 (0) and N (0).
  const double want = 0.5 * (expected({1, 0, 0.5}, {true, true, true}) + expected({1, 0, 0}, {true, true, true}));
  torch::Tensor loss = FrameLoss(desc, batch, t);
  EXPECT_NEAR(loss.item<double>(), want, 1e-5);
  loss.backward();
  EXPECT_GT(desc.grad().abs().sum().item<double>(), 0);  // The loss reaches the descriptors.
  // An invalid column (too close to A to be a negative) does not count.
  batch.valid[0][2] = false;
  EXPECT_NEAR(FrameLoss(desc, batch, t).item<double>(),
              0.5 * (expected({1, 0, 0.5}, {true, true, false}) + expected({1, 0, 0}, {true, true, true})), 1e-5);
  // Every reference alike: the loss is the log of the valid candidates.
  const torch::Tensor same = torch::stack(std::vector<torch::Tensor>(5, torch::stack({e(0), e(1)})));
  batch.valid = torch::ones({2, 3}, torch::kBool);
  batch.near = torch::ones({3, 2}, torch::kBool);
  EXPECT_NEAR(FrameLoss(same, batch, t).item<double>(), std::log(3.0), 1e-5);
}

TEST(KeypointLoss, IsTheCrossEntropyOfTheChannelsSoftmaxesCarriedThroughTheCorrespondences) {
  // One channel, two shared cells, cell i of A corresponding to cell i of B, values [0, 1]:
  // standardised [-1, 1], softmax at temperature 1 p = [1, e^2] / (1 + e^2). Peaks that
  // correspond: the loss is the entropy of p in both directions, and they agree.
  const double p0 = 1 / (1 + std::exp(2.0)), p1 = 1 - p0;
  const torch::Tensor a = torch::tensor({0.0f, 1.0f}).view({1, 1, 2}).requires_grad_(true);
  double agreement = -1;
  torch::Tensor loss = KeypointLoss(a, torch::tensor({0.0f, 1.0f}).view({1, 1, 2}), {0, 1}, {0, 1}, 1.0, &agreement);
  EXPECT_NEAR(loss.item<double>(), -(p0 * std::log(p0) + p1 * std::log(p1)), 1e-5);
  EXPECT_EQ(agreement, 1);
  loss.backward();
  EXPECT_GT(a.grad().abs().sum().item<double>(), 0);  // The loss reaches the tensor.
  // B peaks at the other cell: the cross-entropy of p against its reverse, no agreement.
  loss = KeypointLoss(a, torch::tensor({1.0f, 0.0f}).view({1, 1, 2}), {0, 1}, {0, 1}, 1.0, &agreement);
  EXPECT_NEAR(loss.item<double>(), -(p0 * std::log(p1) + p1 * std::log(p0)), 1e-5);
  EXPECT_EQ(agreement, 0);
  // The same through a permuted correspondence (A's cell 0 is B's cell 1): they agree again.
  loss = KeypointLoss(a, torch::tensor({1.0f, 0.0f}).view({1, 1, 2}), {0, 1}, {1, 0}, 1.0, &agreement);
  EXPECT_NEAR(loss.item<double>(), -(p0 * std::log(p0) + p1 * std::log(p1)), 1e-5);
  EXPECT_EQ(agreement, 1);
  // The scale of a channel does not matter (values are standardised), the temperature does.
  EXPECT_NEAR(KeypointLoss(a * 7 + 3, torch::tensor({0.0f, 1.0f}).view({1, 1, 2}), {0, 1}, {0, 1}, 1.0, &agreement)
                  .item<double>(),
              -(p0 * std::log(p0) + p1 * std::log(p1)), 1e-5);
}

TEST(KeypointLoss, SharesBsMassAmongTheACellsThatMapToOneBCell) {
  // A's cells 0, 1, 2 map to B's cells 5, 7, 7 (a 3 x 3 grid; the other B cells are not
  // shared and do not count). One channel; temperature 1.
  const torch::Tensor a = torch::tensor({0.0f, 1.0f, 2.0f}).view({1, 1, 3});
  torch::Tensor b = torch::zeros({1, 3, 3});
  b[0][1][2] = 4;   // Cell 5.
  b[0][2][1] = -4;  // Cell 7.
  b[0][0][0] = 100;  // Cell 0: not shared, ignored.
  double agreement = -1;
  const double loss = KeypointLoss(a, b, {0, 1, 2}, {5, 7, 7}, 1.0, &agreement).item<double>();
  // By hand: A standardised over its 3 cells, B over its 2 distinct shared cells.
  const double sd_a = std::sqrt(2.0 / 3.0);
  std::vector<double> za = {-1 / sd_a, 0, 1 / sd_a}, pa(3);
  double za_sum = 0;
  for (double z : za) za_sum += std::exp(z);
  for (int i = 0; i < 3; ++i) pa[i] = std::exp(za[i]) / za_sum;
  const double pb5 = std::exp(1.0) / (std::exp(1.0) + std::exp(-1.0)), pb7 = 1 - pb5;
  const double a_to_b = -(pa[0] * std::log(pb5) + (pa[1] + pa[2]) * std::log(pb7));
  const double b_to_a = -(pb5 * std::log(pa[0]) + pb7 / 2 * std::log(pa[1]) + pb7 / 2 * std::log(pa[2]));
  EXPECT_NEAR(loss, 0.5 * (a_to_b + b_to_a), 1e-5);
  EXPECT_EQ(agreement, 0);  // A peaks at cell 2 (-> 7), B at cell 5.
}

TEST(KeypointLoss, WholeImageFormCountsMassOnCellsTheOtherViewDoesNotSee) {
  // One channel on 1 x 3 grids; A's cells 0, 1 correspond to B's 0, 1, cell 2 of each is
  // seen by that view only. Temperature 1. By hand: each view standardised and softmaxed over
  // all three cells; the target is the other view's softmax over its two shared cells.
  const auto expected = [](std::vector<double> a, std::vector<double> b) {
    const auto z = [](std::vector<double> v) {
      double mean = 0, var = 0;
      for (double x : v) mean += x / v.size();
      for (double x : v) var += (x - mean) * (x - mean) / v.size();
      for (double& x : v) x = (x - mean) / (std::sqrt(var) + 1e-6);
      return v;
    };
    const auto log_softmax = [](std::vector<double> v) {
      double sum = 0;
      for (double x : v) sum += std::exp(x);
      for (double& x : v) x -= std::log(sum);
      return v;
    };
    const std::vector<double> za = z(a), zb = z(b), la = log_softmax(za), lb = log_softmax(zb);
    const double sa = std::exp(za[0]) + std::exp(za[1]), sb = std::exp(zb[0]) + std::exp(zb[1]);
    const double a_to_b = -(std::exp(za[0]) / sa * lb[0] + std::exp(za[1]) / sa * lb[1]);
    const double b_to_a = -(std::exp(zb[0]) / sb * la[0] + std::exp(zb[1]) / sb * la[1]);
    return 0.5 * (a_to_b + b_to_a);
  };
  const auto grid = [](std::vector<float> v) { return torch::tensor(v).view({1, 1, 3}); };
  double agreement = -1;
  // A peaks on the cell B does not see: its argmax corresponds to nothing.
  const double off = KeypointLoss(grid({0, 1, 2}), grid({0, 1, 0}), {0, 1}, {0, 1}, 1.0, &agreement, true).item<double>();
  EXPECT_NEAR(off, expected({0, 1, 2}, {0, 1, 0}), 1e-5);
  EXPECT_EQ(agreement, 0);
  // Over the shared cells only the two are the same (A's cell 1 is its peak there, and B's).
  double shared_agreement = -1;
  KeypointLoss(grid({0, 1, 2}), grid({0, 1, 0}), {0, 1}, {0, 1}, 1.0, &shared_agreement);
  EXPECT_EQ(shared_agreement, 1);
  // A peaks on the shared cell that corresponds to B's peak: they agree and the loss is lower.
  const double on = KeypointLoss(grid({0, 2, 1}), grid({0, 1, 0}), {0, 1}, {0, 1}, 1.0, &agreement, true).item<double>();
  EXPECT_NEAR(on, expected({0, 2, 1}, {0, 1, 0}), 1e-5);
  EXPECT_EQ(agreement, 1);
  EXPECT_LT(on, off - 0.1);
}

TEST(KeypointLoss, SpreadIsZeroForEvenMassAndGrowsWhenChannelsShareTheirPeak) {
  // Constant channels: standardised to 0, uniform softmax, the channel mean covers every cell.
  EXPECT_NEAR(KeypointSpread(torch::ones({3, 2, 2}), 0.2).item<double>(), 0, 1e-6);
  // One channel, values [0, 1], temperature 1: p = [1, e^2] / (1 + e^2), log(2 (p0^2 + p1^2)).
  const double p0 = 1 / (1 + std::exp(2.0)), p1 = 1 - p0;
  EXPECT_NEAR(KeypointSpread(torch::tensor({0.0f, 1.0f}).view({1, 1, 2}), 1.0).item<double>(),
              std::log(2 * (p0 * p0 + p1 * p1)), 1e-5);
  // Two channels on four cells: peaks on the same cell spread less than on different cells.
  const torch::Tensor same = torch::tensor({9.0f, 0.0f, 0.0f, 0.0f, 9.0f, 0.0f, 0.0f, 0.0f}).view({2, 1, 4});
  const torch::Tensor apart = torch::tensor({9.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 9.0f, 0.0f}).view({2, 1, 4});
  const double s_same = KeypointSpread(same, 0.2).item<double>(), s_apart = KeypointSpread(apart, 0.2).item<double>();
  EXPECT_NEAR(s_same, std::log(4.0), 1e-3);   // All mass on one cell.
  EXPECT_NEAR(s_apart, std::log(2.0), 1e-3);  // Half on each of two cells: 4 x (1/4 + 1/4).
}

TEST(KeypointLoss, GradientStepsBringTheChannelsPeaksOntoCorrespondingCells) {
  // 16 channels on 4 x 4 grids, B's cells the transpose of A's; random tensors agree by chance
  // only. Plain gradient descent on the loss makes every channel's argmax correspond.
  torch::manual_seed(3);
  const torch::Tensor a = torch::randn({16, 4, 4}).requires_grad_(true);
  const torch::Tensor b = torch::randn({16, 4, 4}).requires_grad_(true);
  std::vector<int64_t> cells_a, cells_b;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) cells_a.push_back(r * 4 + c), cells_b.push_back(c * 4 + r);
  double before = -1, after = -1;
  const double first = KeypointLoss(a, b, cells_a, cells_b, 0.2, &before).item<double>();
  torch::optim::SGD sgd({a, b}, torch::optim::SGDOptions(0.5));
  for (int step = 0; step < 200; ++step) {
    sgd.zero_grad();
    double ignored;
    KeypointLoss(a, b, cells_a, cells_b, 0.2, &ignored).backward();
    sgd.step();
  }
  const double last = KeypointLoss(a, b, cells_a, cells_b, 0.2, &after).item<double>();
  EXPECT_LT(before, 0.5);
  EXPECT_EQ(after, 1);
  EXPECT_LT(last, 0.5 * first);
}

// The frame_infonce column of a training log (one value per 25 steps).
std::vector<double> FrameLossColumn(const fs::path& log_csv) {
  std::ifstream log(log_csv);
  std::string line;
  std::getline(log, line);
  EXPECT_EQ(line, std::string(kCommonLogColumns) + ",frame_infonce");
  std::vector<double> values;
  while (std::getline(log, line)) values.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  return values;
}

TEST(KeypointFrameLoss, RanksEachViewsOwnPairByTheMeanCosineAtTheChannelsKeypoints) {
  // Two channels on a 1 x 2 grid (a cell's descriptor is its two channel values). A0 = B0:
  // cells (3, 0) and (0, 1): channel 0 peaks on cell 0, channel 1 on cell 1, keypoint
  // descriptors (1, 0) and (0, 1). A1 = B1: cells (1, 2) and (0.5, 0): both channels peak on
  // cell 0, both descriptors (1, 2) / sqrt 5. s(own pair) = 1, s(A0, B1) = s(A1, B0) =
  // (1 + 2) / (2 sqrt 5). Standardised over a row's two candidates: +-1, at temperature 0.5
  // logits +-2: the cross-entropy is log(1 + e^-4) in both directions.
  const torch::Tensor v0 = torch::tensor({3.0f, 0.0f, 0.0f, 1.0f}).view({2, 1, 2});  // [C, rows, cols]
  const torch::Tensor v1 = torch::tensor({1.0f, 0.5f, 2.0f, 0.0f}).view({2, 1, 2});
  const torch::Tensor a = torch::stack({v0, v1}).requires_grad_(true);
  const double cross = 3 / (2 * std::sqrt(5.0));
  double top1 = -1, margin = -1;
  torch::Tensor loss = KeypointFrameLoss(a, torch::stack({v0, v1}), 0.5, &top1, &margin);
  EXPECT_NEAR(loss.item<double>(), std::log(1 + std::exp(-4.0)), 1e-4);
  EXPECT_EQ(top1, 1);
  EXPECT_NEAR(margin, 1 - cross, 1e-5);
  loss.backward();
  EXPECT_GT(a.grad().abs().sum().item<double>(), 0);  // The loss reaches the descriptors.
  // The B's exchanged: every view's own pair ranks last.
  loss = KeypointFrameLoss(a, torch::stack({v1, v0}), 0.5, &top1, &margin);
  EXPECT_NEAR(loss.item<double>(), std::log(1 + std::exp(4.0)), 1e-4);
  EXPECT_EQ(top1, 0);
  EXPECT_NEAR(margin, cross - 1, 1e-5);
  // Scores standardised per row: scaling every cell of every view leaves the loss as it is.
  EXPECT_NEAR(KeypointFrameLoss(a * 5, torch::stack({v0, v1}) * 5, 0.5, nullptr, nullptr).item<double>(),
              std::log(1 + std::exp(-4.0)), 1e-4);
  // A further reference-side frame (a near negative) that looks exactly like A0's B: as a
  // candidate of A0 it ties with the positive (A0's cross-entropy >= log 2, the loss >= a
  // quarter of that); not a candidate (valid false) it changes nothing.
  const torch::Tensor refs = torch::stack({v0, v1, v0});
  torch::Tensor valid = torch::ones({2, 3}, torch::kBool);
  valid[1][2] = false;
  EXPECT_GT(KeypointFrameLoss(a, refs, 0.5, &top1, &margin, &valid).item<double>(), std::log(2.0) / 4);
  valid[0][2] = false;
  EXPECT_NEAR(KeypointFrameLoss(a, refs, 0.5, &top1, &margin, &valid).item<double>(), std::log(1 + std::exp(-4.0)),
              1e-4);
  EXPECT_EQ(top1, 1);
  EXPECT_NEAR(margin, 1 - cross, 1e-5);
}

TEST(KeypointFrameLoss, GradientStepsRaiseTheOwnPairsMargin) {
  // Random tensors of 4 pairs, B = A plus much noise (own pairs barely stand out); Adam steps
  // on A's descriptors (its argmax cells may move) must lower the loss and raise the mean
  // keypoint cosine of the pairs over that of the other combinations (measured: loss 1.21 ->
  // 0.05, margin 0.057 -> 0.130).
  torch::manual_seed(3);
  const torch::Tensor base = torch::randn({4, 16, 3, 4});
  torch::Tensor a = base.clone().requires_grad_(true);
  const torch::Tensor b = base + 4 * torch::randn({4, 16, 3, 4});
  double top1 = 0, first_margin = 0, last_margin = 0, first_loss = 0, last_loss = 0;
  torch::optim::Adam adam({a}, torch::optim::AdamOptions(0.01));
  for (int i = 0; i < 40; ++i) {
    adam.zero_grad();
    double margin = 0;
    torch::Tensor loss = KeypointFrameLoss(a, b, 0.5, &top1, &margin);
    if (i == 0) {
      first_margin = margin;
      first_loss = loss.item<double>();
    }
    last_margin = margin;
    last_loss = loss.item<double>();
    loss.backward();
    adam.step();
  }
  EXPECT_LT(last_loss, 0.5 * first_loss) << "loss " << first_loss << " -> " << last_loss;
  EXPECT_GT(last_margin, first_margin + 0.02) << "margin " << first_margin << " -> " << last_margin;
  EXPECT_EQ(top1, 1);
}

TEST_F(TrainFeaturesTest, FrameLossEntersTrainingAndItsLog) {
  // The frame loss on the tiny route (100 m): pairs within 20 m, 2 negatives each 40-100 m
  // from A, on top of the first test's trunk. The tiny scene is too short and repetitive for
  // it to learn much in seconds (measured, seed 11, 2 threads: 1.98 / 1.86 / 1.82 over steps
  // 1-25 / 26-50 / 51-75, against ln 12 = 2.48 for all 12 candidates valid); what this checks
  // is that it is computed, logged and within its range, and that it changes the weights.
  TrainFeaturesOptions o = TinyTraining(Dataset(), tmp_->path() / "frame");
  o.init_from = {summary_->model};  // A random trunk gives every cell the same vector (cosine 0.9995).
  o.max_pair_distance_m = 20;
  o.frame.weight = 3;
  o.frame.negatives = 2;
  o.frame.negative_min_m = 40;
  o.frame.negative_max_m = 100;
  o.steps = 75;
  const TrainSummary s = TrainEveryStep(o);
  const std::vector<double> frame = FrameLossColumn(tmp_->path() / "frame" / "tiny-model.ckpt" / "train_log.csv");
  ASSERT_EQ(frame.size(), 3u);
  for (double f : frame) {
    EXPECT_GT(f, 0.5);               // 4 B's + 8 negatives at most, some too close to count.
    EXPECT_LT(f, std::log(12.0) + 1e-6);
  }
  // The same run without the frame loss ends with other weights.
  TrainFeaturesOptions off = o;
  off.output = tmp_->path() / "frame-off" / "tiny-model.yaml";
  off.frame.weight = 0;
  const TrainSummary s_off = TrainFeatures(off);
  EXPECT_GT(MeanTensorDifference(Dataset(), s.model, s_off.model), 1e-4);
  // Out-of-range options are refused.
  const std::vector<std::function<void(TrainFeaturesOptions&)>> breakers = {
      [](TrainFeaturesOptions& b) { b.frame.negative_max_m = 30; },  // Below the minimum.
      [](TrainFeaturesOptions& b) { b.frame.depth_m = 0; },
      [](TrainFeaturesOptions& b) { b.frame.weight = std::nan(""); },
      [](TrainFeaturesOptions& b) { b.frame.temperature = 0; }};
  ExpectEachRefused(o, breakers);
}

TEST_F(TrainFeaturesTest, KeypointFrameLossEntersTrainingAndItsLog) {
  const TrainFeaturesOptions o = KeypointFrameTraining(tmp_->path() / "keypoint-frame");
  EXPECT_EQ(TrainAndCheckLog(o, kKeypointFrameColumns).size(), 1u);
  // One pair a step has no other pair to rank against; near negatives need frame negatives.
  ExpectEachRefused(o, {[](TrainFeaturesOptions& b) { b.pairs_per_step = 1; },
                        [](TrainFeaturesOptions& b) { b.keypoint.frame_weight = -1; },
                        [](TrainFeaturesOptions& b) { b.keypoint.frame_temperature = 0; },
                        [](TrainFeaturesOptions& b) { b.frame.negatives = 0; }});
}

TEST(HalfMeanLoss, DescriptorsAreTheUnitMeansOfEachHalfsUnitCellsWithoutAnOddMiddleColumn) {
  // C = 2, 2 rows x 3 columns. Left column: (3, 0) and (0, 1), unit (1, 0) and (0, 1), mean
  // (0.5, 0.5), unit (0.7071, 0.7071). Right column: (2, 0) and (4, 0), unit mean (1, 0). The
  // middle column, (0, 100) and (0, -7), is in neither half. Each half / sqrt(2).
  const torch::Tensor dense = torch::tensor({3.f, 0.f, 2.f, 0.f, 1.f, 4.f,      // channel 0: rows 0 and 1
                                             0.f, 100.f, 0.f, 1.f, -7.f, 0.f})  // channel 1
                                  .view({1, 2, 2, 3});
  const torch::Tensor hm = HalfMeanDescriptors(dense);
  ASSERT_EQ(hm.sizes(), (std::vector<int64_t>{1, 4}));
  const float want[4] = {0.5f, 0.5f, static_cast<float>(1 / std::sqrt(2.0)), 0.f};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(hm[0][k].item<float>(), want[k], 1e-6) << k;
  // An even width splits in the middle: columns 0-1 left, 2-3 right; unit length.
  const torch::Tensor even = torch::tensor({1.f, 0.f, 0.f, 0.f, 0.f, 1.f, 1.f, 1.f}).view({1, 2, 1, 4});
  const torch::Tensor he = HalfMeanDescriptors(even);
  // Left: (1, 0) and (0, 1), unit mean (0.7071, 0.7071); right: (0, 1) twice, unit (0, 1).
  const float want_e[4] = {0.5f, 0.5f, 0.f, static_cast<float>(1 / std::sqrt(2.0))};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(he[0][k].item<float>(), want_e[k], 1e-6) << k;
  EXPECT_NEAR(he.norm().item<float>(), 1.f, 1e-6);
}

TEST(HalfMeanLoss, DescriptorsAreTheHalfMeansTheLearnedModelAppendsAtInference) {
  // What training ranks must be what inference builds: a model with cell_half_mean_weight 0.3
  // appends to every cell of a half n sqrt(0.3 / 0.7) times that half's unit mean cell (n the
  // cell's norm). 112 x 64 at stride 16 is 7 x 4 cells: an odd middle column, in neither half.
  LearnedModelInfo info = TinyModel();
  info.input_width = 112;
  info.input_height = 64;
  info.cell_half_mean_weight = 0.3;
  cv::Mat image(64, 112, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  const DenseTensor t = LearnedModel::Create(info, 5)->Extract(image);
  const int C = info.channels;
  ASSERT_EQ(t.channels, 2 * C);
  ASSERT_EQ(t.cols, 7);
  torch::Tensor dense = torch::empty({1, C, t.rows, t.cols});
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c)
      for (int k = 0; k < C; ++k) dense[0][k][r][c] = t.data[(static_cast<size_t>(r) * t.cols + c) * t.channels + k];
  const torch::Tensor hm = HalfMeanDescriptors(dense) * std::sqrt(2.0);  // Each half at unit length.
  const double scale = std::sqrt(0.3 / 0.7);
  for (int r = 0; r < t.rows; ++r)
    for (const int c : {0, 2, 4, 6}) {  // Left, left, right, right.
      const int h = c < t.cols / 2 ? 0 : 1;
      const float* x = &t.data[(static_cast<size_t>(r) * t.cols + c) * t.channels];
      double n = 0;
      for (int k = 0; k < C; ++k) n += static_cast<double>(x[k]) * x[k];
      n = std::sqrt(n);
      for (int k = 0; k < C; ++k)
        EXPECT_NEAR(x[C + k], n * scale * hm[0][h * C + k].item<double>(), 1e-5 * n) << r << " " << c << " " << k;
    }
}

TEST(HalfMeanLoss, PlaceLossIsTheCrossEntropyOverTheValidCandidatesInTheirPairsOrientation) {
  // P = 2 anchors A_0 = [1, 0], A_1 = [0, 1] ([left, right], C = 1); candidates B_0 = [0, 1] and
  // B_1 = [1, 0], both exchanged (opposing cameras: [1, 0] and [0, 1], each its anchor's), and a
  // negative N = [1, 0] not exchanged. Scores: row 0 (1, 0, 1), row 1 (0, 1, 0).
  const torch::Tensor hm =
      torch::tensor({1.f, 0.f, 0.f, 1.f, 0.f, 1.f, 1.f, 0.f, 1.f, 0.f}).view({5, 2}).requires_grad_(true);
  const double t = 0.5;
  const auto ce = [&](std::vector<double> scores) {  // Column 0 is the row's positive here.
    double z = 0;
    for (double s : scores) z += std::exp(s / t);
    return -(scores[0] / t - std::log(z));
  };
  torch::Tensor loss = HalfMeanPlaceLoss(hm, 2, {1, 1, 0}, torch::Tensor(), t);
  EXPECT_NEAR(loss.item<double>(), 0.5 * (ce({1, 0, 1}) + ce({1, 0, 0})), 1e-5);
  loss.backward();
  EXPECT_GT(hm.grad().abs().sum().item<double>(), 0);  // The loss reaches the descriptors.
  // A candidate too close to its row's anchor to be a negative does not count.
  torch::Tensor valid = torch::ones({2, 3}, torch::kBool);
  valid[0][2] = false;
  EXPECT_NEAR(HalfMeanPlaceLoss(hm, 2, {1, 1, 0}, valid, t).item<double>(), 0.5 * (ce({1, 0}) + ce({1, 0, 0})), 1e-5);
  // Without the exchange each anchor's positive is the other half: scores row 0 (0, 1, 1),
  // row 1 (1, 0, 0).
  EXPECT_NEAR(HalfMeanPlaceLoss(hm, 2, {0, 0, 0}, torch::Tensor(), t).item<double>(),
              0.5 * (ce({0, 1, 1}) + ce({0, 1, 0})), 1e-5);
}

TEST_F(TrainFeaturesTest, HalfMeanPlaceLossEntersTrainingAndItsLog) {
  // The half-mean place loss with the keypoint frame loss's near negatives (4 B's and 12
  // negatives a step, some too close to A to count), on top of the first test's trunk:
  // computed, logged, within its range, and it changes the weights.
  TrainFeaturesOptions o = KeypointFrameTraining(tmp_->path() / "half-mean");
  o.half_mean_weight = 1;
  std::vector<LogColumn> columns = kKeypointFrameColumns;
  columns.push_back({"half_mean_place_infonce", 1e-12, std::log(16.0) + 1e-6});
  EXPECT_EQ(TrainAndCheckLog(o, columns).size(), 1u);
  TrainFeaturesOptions off = o;
  off.output = tmp_->path() / "half-mean-off" / "tiny-model.yaml";
  off.half_mean_weight = 0;
  TrainEveryStep(off);
  EXPECT_GT(MeanTensorDifference(Dataset(), o.output, off.output), 1e-4);
  // Out of range: a negative or NaN weight, a zero temperature; with mirrored B's (their
  // halves would need turning back) or without the trunk.
  ExpectEachRefused(o, {[](TrainFeaturesOptions& b) { b.half_mean_weight = -1; },
                        [](TrainFeaturesOptions& b) { b.half_mean_weight = std::nan(""); },
                        [](TrainFeaturesOptions& b) { b.half_mean_temperature = 0; },
                        [](TrainFeaturesOptions& b) { b.mirror = true; },
                        [](TrainFeaturesOptions& b) { b.global_only = true; }});
}

// Focused pairs (--focus-fraction): the tiny world's night traverse (backward_night,
// night_autumn) as A and its summer one (forward_summer, overcast_summer) as B in every
// focused batch; unfocused batches draw both orders and same-traverse pairs; a condition no
// view has is InputError naming the option and the condition.
TEST_F(TrainFeaturesTest, FocusedBatchesDrawAAndBFromTheirConditions) {
  TrainFeaturesOptions o = TinyTraining(Dataset(), tmp_->path() / "focus");
  auto count = [](const std::vector<SampledPair>& pairs) {
    int night_to_summer = 0;
    for (const SampledPair& p : pairs)
      night_to_summer += p.traverse_a == "backward_night" && p.traverse_b == "forward_summer";
    return night_to_summer;
  };
  const std::vector<SampledPair> plain = SampleTrainingPairs(o, 20);
  ASSERT_EQ(plain.size(), 20u * o.pairs_per_step);
  EXPECT_LT(count(plain), static_cast<int>(plain.size()) / 2);  // Every order and traverse.

  o.focus_fraction = 1;
  o.focus_a_conditions = {"night_autumn"};
  o.focus_b_conditions = {"overcast_summer"};
  const std::vector<SampledPair> focused = SampleTrainingPairs(o, 20);
  ASSERT_EQ(focused.size(), plain.size());
  EXPECT_EQ(count(focused), static_cast<int>(focused.size()));

  o.focus_fraction = 0.5;
  const int half = count(SampleTrainingPairs(o, 20));
  EXPECT_GT(half, count(plain));
  EXPECT_LT(half, static_cast<int>(plain.size()));

  o.focus_b_conditions = {"snow"};
  try {
    SampleTrainingPairs(o, 1);
    ADD_FAILURE() << "an unknown focus condition was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--focus-b-conditions: no training view has condition 'snow'"),
              std::string::npos) << e.what();
  }
  o.focus_b_conditions.clear();
  EXPECT_THROW(o.Check(), InputError);  // A focus needs both lists.
  o.focus_b_conditions = {"overcast_summer"};
  o.focus_fraction = 1.5;
  EXPECT_THROW(o.Check(), InputError);
}

// A model soup by hand: each tensor the mean over the sources that have it with that name
// and shape; a source whose tensor has another shape does not count; integer buffers take
// the last source's.
TEST(AverageMatching, EachTensorIsTheMeanOverTheSourcesWithItsShape) {
  struct Net : torch::nn::Module {
    explicit Net(int out) {
      fc = register_module("fc", torch::nn::Linear(2, out));
      bn = register_module("bn", torch::nn::BatchNorm1d(2));
    }
    torch::nn::Linear fc{nullptr};
    torch::nn::BatchNorm1d bn{nullptr};
  };
  Net target(3), a(3), b(3), other(4);
  torch::NoGradGuard guard;
  a.fc->weight.fill_(1);
  b.fc->weight.fill_(4);
  other.fc->weight.fill_(100);  // [4, 2]: not [3, 2], so it is left out of fc.weight.
  a.fc->bias.fill_(-1);
  b.fc->bias.fill_(2);
  other.bn->running_mean.fill_(6);  // bn has the same shape in all three.
  a.bn->num_batches_tracked.fill_(3);
  b.bn->num_batches_tracked.fill_(5);
  other.bn->num_batches_tracked.fill_(7);
  const int n = AverageMatching(target, {&a, &b, &other});
  EXPECT_EQ(n, 2 + 2 + 3);  // fc weight and bias, bn weight and bias; bn's three buffers.
  EXPECT_TRUE(torch::allclose(target.fc->weight, torch::full({3, 2}, 2.5)));
  EXPECT_TRUE(torch::allclose(target.fc->bias, torch::full({3}, 0.5)));
  EXPECT_TRUE(torch::allclose(target.bn->running_mean, torch::full({2}, 2.0)));  // (0 + 0 + 6) / 3.
  EXPECT_EQ(target.bn->num_batches_tracked.item<long>(), 7);
}

// --init-average: a run starts from the mean of its --init-from models (here the suite's
// trained model and a fresh one); one step at a learning rate of 1e-12 leaves the
// convolutions at that mean, where --init-from alone leaves them at the last model's.
TEST_F(TrainFeaturesTest, InitAverageStartsFromTheMeanOfTheModels) {
  const fs::path fresh = tmp_->path() / "fresh" / "fresh.yaml";
  fs::create_directories(fresh.parent_path());
  LearnedModel::Create(TinyModel(), 99)->Save(fresh);
  auto run = [&](const std::string& name, bool average) {
    TrainFeaturesOptions o = TinyTraining(Dataset(), tmp_->path() / name);
    o.init_from = {summary_->model, fresh};
    o.init_average = average;
    o.steps = 1;
    o.learning_rate = 1e-12;
    return LearnedModel::Load(TrainFeatures(o).model);
  };
  const auto trained = LearnedModel::Load(summary_->model);
  const auto start = LearnedModel::Load(fresh);
  const auto averaged = run("average", true);
  const auto last = run("last", false);
  const auto params = [](const LearnedModel& m) { return m.holder().net->named_parameters(); };
  int convolutions = 0;
  for (const auto& p : params(*averaged)) {
    if (p.key().find("weight") == std::string::npos || p.value().dim() != 4) continue;
    ++convolutions;
    const torch::Tensor mean = (*params(*trained).find(p.key()) + *params(*start).find(p.key())) / 2;
    EXPECT_TRUE(torch::allclose(p.value(), mean, 1e-5, 1e-6)) << p.key();
    EXPECT_TRUE(torch::allclose(*params(*last).find(p.key()), *params(*start).find(p.key()), 1e-5, 1e-6)) << p.key();
  }
  EXPECT_GE(convolutions, 5);
}

TEST(MostSimilarFramesBeyond, TakesTheHighestScoringFramesAtLeastTheDistanceAway) {
  // Ten frames 10 m apart on x, A at x = 0: frames 0-2 lie closer than 30 m and are never
  // taken, whatever they score; of the rest the highest scores first, ties by the lower index.
  std::vector<Eigen::Vector3d> centres;
  for (int j = 0; j < 10; ++j) centres.emplace_back(10.0 * j, 0, 0);
  const std::vector<float> score = {0.99f, 0.98f, 0.97f, 0.10f, 0.80f, 0.20f, 0.80f, 0.95f, -0.5f, 0.30f};
  const Eigen::Vector3d a(0, 0, 0);
  EXPECT_EQ(MostSimilarFramesBeyond(score, centres, a, 30, 3), (std::vector<int>{7, 4, 6}));
  EXPECT_EQ(MostSimilarFramesBeyond(score, centres, a, 30, 0), std::vector<int>{});
  EXPECT_EQ(MostSimilarFramesBeyond(score, centres, a, 75, 5), (std::vector<int>{9, 8}));  // Only two that far.
  EXPECT_EQ(MostSimilarFramesBeyond(score, centres, a, 0, 2), (std::vector<int>{0, 1}));
  EXPECT_EQ(MostSimilarFramesBeyond(score, centres, Eigen::Vector3d(90, 0, 0), 45, 2), (std::vector<int>{0, 1}));
}

TEST_F(TrainFeaturesTest, MinedFrameNegativesAreHarderThanDrawnOnes) {
  // The keypoint frame loss with its near negatives mined by the model's own tensor_mean
  // head (bank of every tiny frame, recomputed at steps 0 and 10) against drawn at random,
  // from the same trunk, seed and steps: the look-alikes are harder to rank below the pair's
  // own B, so the loss is higher and the own pair wins less often. Measured (seed 5, 2
  // threads): cross-entropy 3.42 mined against 3.18 drawn, own pair first 0.240 against 0.265.
  auto run = [&](bool mined) {
    TrainFeaturesOptions o = KeypointFrameTraining(tmp_->path() / (mined ? "mined" : "drawn"));
    o.frame.negatives_mined = mined;
    o.bank_every = 10;
    o.seed = 5;
    const auto rows = TrainAndCheckLog(o, kKeypointFrameColumns);
    EXPECT_EQ(rows.size(), 1u);
    return rows.empty() ? std::vector<double>(10, 0) : rows[0];
  };
  const std::vector<double> mined = run(true), drawn = run(false);
  ASSERT_EQ(mined.size(), 10u);
  ASSERT_EQ(drawn.size(), 10u);
  EXPECT_GT(mined[7], drawn[7] + 0.05) << "keypoint frame cross-entropy";
  EXPECT_LT(mined[8], drawn[8]) << "own pair first share";
  // Mined negatives need a frame loss that uses them.
  TrainFeaturesOptions o = TinyTraining(Dataset(), tmp_->path() / "refused");
  o.frame.negatives_mined = true;
  ExpectEachRefused(o, {[](TrainFeaturesOptions&) {}});
  o.keypoint.frame_weight = 1;
  o.keypoint.frame_near_negatives = true;
  ExpectEachRefused(o, {[](TrainFeaturesOptions& b) { b.frame.negatives = 0; }});
}

TEST_F(TrainFeaturesTest, KeypointLossEntersTrainingAndItsLog) {
  // The keypoint loss (whole-image form) and its spread term on the tiny route, on top of the
  // first test's trunk: computed, logged and within their ranges. The agreement is a share of
  // channels; the spread lies between 0 and log(cells) (15 x 20 cells at 320 x 240).
  TrainFeaturesOptions o = TinyTraining(Dataset(), tmp_->path() / "keypoint");
  o.init_from = {summary_->model};
  o.keypoint.weight = 1;
  o.keypoint.whole_image = true;
  o.keypoint.spread_weight = 1;
  o.steps = 50;
  const auto rows = TrainAndCheckLog(o, {{"keypoint_cross_entropy", 1e-12, kInf},
                                         {"keypoint_argmax_agreement", 0, 1},
                                         {"keypoint_spread", 0, std::log(300.0) + 1e-6}});
  EXPECT_EQ(rows.size(), 2u);
  // Out-of-range options are refused: the spread needs the keypoint loss.
  ExpectEachRefused(o, {[](TrainFeaturesOptions& b) { b.keypoint.weight = 0; },
                        [](TrainFeaturesOptions& b) { b.keypoint.spread_weight = -1; },
                        [](TrainFeaturesOptions& b) { b.keypoint.weight = std::nan(""); },
                        [](TrainFeaturesOptions& b) { b.keypoint.temperature = 0; }});
}

TEST_F(TrainFeaturesTest, ResumeContinuesFromTheCheckpoint) {
  TrainFeaturesOptions o = TinyTraining(Dataset(), tmp_->path() / "resume");
  o.steps = 10;
  const TrainSummary first = TrainFeatures(o);
  EXPECT_EQ(first.steps, 10);
  o.steps = 15;
  o.resume = true;
  const TrainSummary second = TrainFeatures(o);
  EXPECT_EQ(second.first_step, 10);
  EXPECT_EQ(second.steps, 15);
  EXPECT_EQ(LearnedModel::Load(o.output)->info().steps, 15);
}

TEST_F(TrainFeaturesTest, LearnedBackendIsThreadCountIndependent) {
  FeatureExtractorOptions fo;
  fo.type = "learned";
  fo.Backend<LearnedFeatureOptions>().model = summary_->model.string();
  const auto extractor = FeatureExtractor::Create(fo);
  const janus::Dataset ds = janus::Dataset::Open(Dataset());
  const int n = 12;
  auto run = [&](int threads) {
    std::vector<DenseTensor> out(n);
    ParallelFor(n, threads, [&](long i) { out[i] = extractor->Extract(ds.ReadRgb("forward_summer", "rear", static_cast<int>(i))); });
    return out;
  };
  const auto one = run(1), two = run(2);
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(one[i].data.size(), two[i].data.size());
    EXPECT_EQ(0, std::memcmp(one[i].data.data(), two[i].data.data(), one[i].data.size() * sizeof(float))) << "frame " << i;
  }
}

TEST_F(TrainFeaturesTest, ModelRecordsTheCommandExactlyAsTyped) {
  // Every option typed, including ones a re-built command line used to drop
  // (--correspondences, --max-minutes, --absolute-weight, --channels, --widths), and an output path
  // that needs quoting: the recorded command must re-run exactly this.
  const fs::path out = tmp_->path() / "cli run" / "m.yaml";
  const std::string args = "-q train features " + Dataset().string() + " -o '" + out.string() +
                           "' --steps 2 --pairs 2 --correspondences 8 --min-correspondences 4"
                           " --max-minutes 5 --absolute-weight 0.5 --input-width 160"
                           " --input-height 128 --channels 32 --widths 8 8 16 24 --validate-every 0 --seed 3";
  const auto r = RunJanus(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto model = LearnedModel::Load(out);
  EXPECT_EQ(model->info().command, "janus " + args);
  EXPECT_EQ(model->info().widths, (std::vector<int>{8, 8, 16, 24}));
  EXPECT_EQ(model->info().channels, 32);
  // Three widths are refused by the parser (exit 2, the option named), not padded.
  const auto three = RunJanus("-q train features " + Dataset().string() + " -o " +
                              (tmp_->path() / "three.yaml").string() + " --steps 1 --widths 8 8 16");
  EXPECT_EQ(three.exit_code, 2);
  EXPECT_NE(three.err.find("--widths"), std::string::npos) << three.err;
  EXPECT_FALSE(fs::exists(tmp_->path() / "three.yaml"));
}

TEST_F(TrainFeaturesTest, TruncatedOrMismatchedModelIsInputErrorNamingTheFile) {
  const fs::path dir = tmp_->path() / "bad";
  fs::create_directories(dir);
  const fs::path src_yaml = summary_->model;
  const fs::path src_pt = fs::path(src_yaml).replace_extension(".pt");
  // Truncated weights.
  fs::copy_file(src_yaml, dir / "tiny-model.yaml");
  const std::string bytes = ReadFile(src_pt);
  WriteFileAtomic(dir / "tiny-model.pt", bytes.substr(0, bytes.size() / 2));
  try {
    LearnedModel::Load(dir / "tiny-model.yaml");
    FAIL() << "truncated weights loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "tiny-model.pt").string()), std::string::npos) << e.what();
  }
  // The CLI: exit 2 and one line naming the file.
  const auto r = RunJanus("-q extract " + Dataset().string() + " --traverse forward_summer --camera rear "
                          "--features learned --model " + (dir / "tiny-model.yaml").string() +
                          " --store " + (dir / "store").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("tiny-model.pt"), std::string::npos) << r.err;
  // Whole weights but a description that does not fit them (other channel count).
  fs::copy_file(src_pt, dir / "tiny-model.pt", fs::copy_options::overwrite_existing);
  std::string yaml = ReadFile(src_yaml);
  const size_t at = yaml.find("channels: 32");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 12, "channels: 48");
  WriteFileAtomic(dir / "tiny-model.yaml", yaml);
  try {
    LearnedModel::Load(dir / "tiny-model.yaml");
    FAIL() << "mismatched model loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("do not fit"), std::string::npos) << e.what();
  }
  // A missing model.
  EXPECT_THROW(LearnedModel::Load(dir / "nothing.yaml"), InputError);
}

}  // namespace
}  // namespace janus::experiments
