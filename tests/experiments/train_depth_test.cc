// janus train depth on the tiny scene for a few seconds: the loss falls and the model and
// checkpoint load and resume; the learned depth source fills seq2single's depth table with the
// shape the gt source gives, identically for 1 and 2 threads; a missing, truncated or
// mismatched model file is exit 2 naming the file.
#include <fstream>

#include <gtest/gtest.h>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "core/rng.h"
#include "experiments/train_depth.h"
#include "matcher/depth/keypoint_depth_source.h"
#include "tests/experiments/tiny_sweep.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using testing_util::RunJanus;
using testing_util::TempDir;

TrainDepthOptions TinyTraining(const fs::path& dataset, const fs::path& out) {
  TrainDepthOptions o;
  o.datasets = {dataset};
  o.output = out / "tiny-depth.yaml";
  o.model.input_width = 64;  // The tiny scene is 160x120.
  o.model.input_height = 48;
  o.model.widths = {8, 8, 16, 16};
  o.model.head_width = 4;
  o.batch = 4;
  o.augment = false;
  o.learning_rate = 3e-3;
  o.steps = 60;
  o.checkpoint_every = 20;
  o.validate_every = 0;
  o.validation = dataset;  // Only to exercise validation here; never an evaluation world in real use.
  o.validation_frames = 8;
  o.threads = 1;  // One libtorch thread: no intra-op barriers to stall on a shared machine.
  o.seed = 5;
  return o;
}

class TrainDepthTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir();
    testing_util::GenerateTinyDataset(Dataset());
    summary_ = new TrainDepthSummary(TrainDepth(TinyTraining(Dataset(), tmp_->path() / "run")));
  }
  static void TearDownTestSuite() {
    delete summary_;
    delete tmp_;
  }
  static fs::path Dataset() { return tmp_->path() / "tiny"; }
  static fs::path Model() { return summary_->model; }
  static TempDir* tmp_;
  static TrainDepthSummary* summary_;

  // forward_summer/rear with random tensors and their keypoints (as the sweep builds them).
  static MatchTraverse Reference(const janus::Dataset& ds, std::vector<DenseTensor>* tensors) {
    const int frames = 6;
    Rng rng(3);
    for (int f = 0; f < frames; ++f) {
      DenseTensor x(6, 8, 16);
      for (float& v : x.data) v = static_cast<float>(rng.Uniform());
      tensors->push_back(x);
    }
    MatchTraverse mt;
    mt.name = "forward_summer/rear";
    for (const auto& x : *tensors) mt.tensors.push_back(x.View());
    ComputeAllKeypoints(&mt, 1);
    mt.dataset = &ds;
    mt.traverse = "forward_summer";
    mt.camera = "rear";
    return mt;
  }
};
TempDir* TrainDepthTest::tmp_ = nullptr;
TrainDepthSummary* TrainDepthTest::summary_ = nullptr;

TEST_F(TrainDepthTest, LossFallsAndTheCheckpointLoads) {
  EXPECT_EQ(summary_->steps, 60);
  EXPECT_FALSE(summary_->interrupted);
  // The untrained net predicts ~6 m everywhere (sigmoid(0) in log space): 60 steps on one
  // tiny world must cut the scale-invariant log loss clearly.
  EXPECT_GT(summary_->first_loss, 0.1);
  EXPECT_LT(summary_->last_loss, 0.6 * summary_->first_loss)
      << "first " << summary_->first_loss << " last " << summary_->last_loss;
  ASSERT_EQ(summary_->validation.size(), 1u);
  EXPECT_GT(summary_->validation[0].delta1, 0.3);
  const auto model = DepthModel::Load(Model());
  EXPECT_EQ(model->info().steps, 60);
  EXPECT_EQ(model->info().input_width, 64);
  const cv::Mat img = janus::Dataset::Open(Dataset()).ReadRgb("forward_summer", "rear", 2);
  const cv::Mat d = model->Predict(img);
  EXPECT_EQ(d.size(), img.size());
  double lo, hi;
  cv::minMaxLoc(d, &lo, &hi);
  EXPECT_GE(lo, model->info().min_depth_m * 0.999);
  EXPECT_LE(hi, model->info().max_depth_m * 1.001);
  // The checkpoint holds a loadable model of the same step, and its log the loss columns.
  const fs::path ckpt = tmp_->path() / "run" / "tiny-depth.ckpt";
  EXPECT_EQ(DepthModel::Load(ckpt / "model.yaml")->info().steps, 60);
  std::ifstream log(ckpt / "train_log.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_EQ(header, "step,scale_invariant,far_hinge,smoothness,learning_rate,seconds");
}

TEST_F(TrainDepthTest, ResumeContinuesFromTheCheckpoint) {
  TrainDepthOptions o = TinyTraining(Dataset(), tmp_->path() / "resume");
  o.validation.clear();
  o.steps = 10;
  o.checkpoint_every = 5;
  EXPECT_EQ(TrainDepth(o).steps, 10);
  o.steps = 14;
  o.resume = true;
  const TrainDepthSummary second = TrainDepth(o);
  EXPECT_EQ(second.first_step, 10);
  EXPECT_EQ(second.steps, 14);
  EXPECT_EQ(DepthModel::Load(o.output)->info().steps, 14);
}

TEST_F(TrainDepthTest, LearnedSourceFillsTheDepthTableLikeGtAndIsThreadCountIndependent) {
  const janus::Dataset ds = janus::Dataset::Open(Dataset());
  std::vector<DenseTensor> tensors;
  MatchTraverse mt = Reference(ds, &tensors);
  SetKeypointDepths(*DepthSource::Create(DepthSourceOptions()), {}, 1, &mt);
  const auto gt = mt.keypoint_depth_m;
  DepthSourceOptions learned;
  learned.type = "learned";
  learned.learned.model = Model().string();
  const auto source = DepthSource::Create(learned);
  EXPECT_EQ(source->Name(), "learned");
  SetKeypointDepths(*source, {}, 1, &mt);
  const auto one = mt.keypoint_depth_m;
  SetKeypointDepths(*source, {}, 2, &mt);
  const auto two = mt.keypoint_depth_m;
  ASSERT_EQ(one.size(), gt.size());
  for (size_t f = 0; f < gt.size(); ++f) {
    ASSERT_EQ(one[f].size(), gt[f].size()) << f;
    for (float v : one[f]) EXPECT_TRUE(v >= 0.5f && v <= 80.f) << v;
  }
  EXPECT_NE(one, gt);
  EXPECT_EQ(one, two);  // Bit-identical for 1 and 2 threads.
  // Median alignment to gt changes the depths and stays thread-count independent.
  learned.learned.align = "median";
  const auto aligned = DepthSource::Create(learned);
  SetKeypointDepths(*aligned, {}, 2, &mt);
  EXPECT_NE(mt.keypoint_depth_m, one);
  const auto aligned_two = mt.keypoint_depth_m;
  SetKeypointDepths(*aligned, {}, 1, &mt);
  EXPECT_EQ(mt.keypoint_depth_m, aligned_two);
  // The cache key holds the weights.
  EXPECT_NE(learned.Describe().find(DepthModel::Load(Model())->weights_id()), std::string::npos);
}

TEST_F(TrainDepthTest, MissingOrMismatchedModelIsExitTwoNamingTheFile) {
  const fs::path dir = tmp_->path() / "bad";
  fs::create_directories(dir);
  auto evaluate = [&](const fs::path& model) {
    return RunJanus("-q evaluate-depth " + Dataset().string() + " -t forward_summer -c rear --count 2 "
                    "--source learned --model " + model.string());
  };
  auto r = evaluate(dir / "nothing.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((dir / "nothing.yaml").string()), std::string::npos) << r.err;
  // Truncated weights.
  const fs::path src_pt = fs::path(Model()).replace_extension(".pt");
  fs::copy_file(Model(), dir / "tiny-depth.yaml");
  const std::string bytes = ReadFile(src_pt);
  WriteFileAtomic(dir / "tiny-depth.pt", bytes.substr(0, bytes.size() / 2));
  r = evaluate(dir / "tiny-depth.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((dir / "tiny-depth.pt").string()), std::string::npos) << r.err;
  // Whole weights, but a description they do not fit (other widths).
  fs::copy_file(src_pt, dir / "tiny-depth.pt", fs::copy_options::overwrite_existing);
  std::string yaml = ReadFile(Model());
  const size_t at = yaml.find("widths: [8, 8, 16, 16]");
  ASSERT_NE(at, std::string::npos) << yaml;
  yaml.replace(at, 22, "widths: [8, 8, 16, 24]");
  WriteFileAtomic(dir / "tiny-depth.yaml", yaml);
  r = evaluate(dir / "tiny-depth.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((dir / "tiny-depth.pt").string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("do not fit"), std::string::npos) << r.err;
  // The good model runs through the CLI.
  r = evaluate(Model());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("learned"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace janus::experiments
