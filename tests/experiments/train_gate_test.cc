// janus train gate: the image features against a hand computation, the two fits on synthetic
// data they must solve, the gated global descriptor against its definition (bright, dark,
// saved and loaded, bad keys), and the command on the tiny scene (thread-count independent).
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "experiments/train_gate.h"
#include "matcher/learned_model.h"
#include "tests/experiments/tiny_sweep.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using testing_util::InputErrorOf;
using testing_util::RunJanus;
using testing_util::TempDir;

TEST(ImageConditionFeatures, AreTheColourMeansSpreadAndSaturationOfTheImageAndItsTopThird) {
  // 6 rows: the top 2 pure blue (255, 0, 0 in BGR), the rest grey 100.
  cv::Mat img(6, 4, CV_8UC3, cv::Scalar(100, 100, 100));
  img.rowRange(0, 2).setTo(cv::Scalar(255, 0, 0));
  const std::vector<double> f = ImageConditionFeatures(img);
  ASSERT_EQ(f.size(), static_cast<size_t>(kConditionFeatures));
  const double g = 100 / 255.0;
  EXPECT_NEAR(f[0], (2 * 1.0 + 4 * g) / 6, 1e-12);  // Blue.
  EXPECT_NEAR(f[1], 4 * g / 6, 1e-12);
  EXPECT_NEAR(f[2], 4 * g / 6, 1e-12);
  // The mean of the three: 1/3 on the top rows, g below; its standard deviation.
  const double m = (2 * (1 / 3.0) + 4 * g) / 6;
  EXPECT_NEAR(f[3], std::sqrt((2 * std::pow(1 / 3.0 - m, 2) + 4 * std::pow(g - m, 2)) / 6), 1e-7);
  EXPECT_NEAR(f[4], 1, 1e-12);  // The top third: blue only.
  EXPECT_NEAR(f[5], 0, 1e-12);
  EXPECT_NEAR(f[6], 0, 1e-12);
  EXPECT_NEAR(f[7], 0, 1e-7);
  EXPECT_NEAR(f[8], 2 / 6.0, 1e-12);  // Saturation 1 on the blue rows, 0 on the grey.
  EXPECT_NEAR(f[9], 1, 1e-12);
  // A grey image: the same as its colour copy.
  cv::Mat grey(6, 4, CV_8UC1, cv::Scalar(100));
  EXPECT_EQ(ImageConditionFeatures(grey), ImageConditionFeatures(cv::Mat(6, 4, CV_8UC3, cv::Scalar(100, 100, 100))));
}

TEST(FitLogistic, SeparatesTwoClassesAndRefusesOneClass) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0, 1);
  std::vector<std::vector<double>> x;
  std::vector<int> y;
  for (int i = 0; i < 200; ++i) {
    const int c = i % 2;
    x.push_back({normal(rng) + (c ? 3 : -3), 100 + 10 * normal(rng)});  // Only the first tells.
    y.push_back(c);
  }
  const LogisticFit f = FitLogistic(x, y);
  EXPECT_EQ(f.accuracy, 1.0);
  EXPECT_GT(std::abs(f.weights[0]), 5 * std::abs(f.weights[1]));
  EXPECT_NEAR(f.mean[1], 100, 2);
  EXPECT_NE(InputErrorOf([&] { FitLogistic(x, std::vector<int>(200, 1)); }).find("both classes"), std::string::npos);
  EXPECT_NE(InputErrorOf([&] { FitLogistic({}, {}); }).find("at least one"), std::string::npos);
}

TEST(FitBlockWeights, WeighsTheBlockThatTellsThePlaceAboveTheOneThatDoesNot) {
  // 20 queries x 20 references, query q's place is reference q. Block 0 is the place's
  // similarity plus noise, block 1 noise only: the fit must weigh block 0 up and the loss fall.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0, 1);
  std::vector<BlockSimilaritySet> sets(2);
  for (auto& s : sets) {
    s.components.assign(2, Eigen::MatrixXd(20, 20));
    s.positives.setZero(20, 20);
    for (int q = 0; q < 20; ++q)
      for (int r = 0; r < 20; ++r) {
        s.components[0](q, r) = 0.02 * ((q == r) + 0.8 * normal(rng));
        s.components[1](q, r) = 0.02 * 2 * normal(rng);
        s.positives(q, r) = q == r;
      }
  }
  const BlockWeightFit f = FitBlockWeights(sets, 100, 0.05);
  ASSERT_EQ(f.weights.size(), 2u);
  EXPECT_LT(f.last_loss, f.first_loss - 0.3) << f.first_loss << " " << f.last_loss;
  EXPECT_GT(f.weights[0], 3 * f.weights[1]) << f.weights[0] << " " << f.weights[1];
  EXPECT_EQ(FitBlockWeights(sets, 100, 0.05).weights, f.weights);  // Deterministic.
  sets[1].components.pop_back();
  EXPECT_NE(InputErrorOf([&] { FitBlockWeights(sets, 10, 0.05); }).find("the same blocks"), std::string::npos);
}

// The small colour model with a cell VLAD of 2 centres, saved as `yaml` and loaded (inference mode).
std::unique_ptr<LearnedModel> WithVlad(const fs::path& yaml) {
  std::unique_ptr<LearnedModel> m = LearnedModel::Create(testing_util::SmallColourHalfMeanModelInfo(), 3);
  std::vector<float> centres = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0.6f, 0.8f, 0, 0, 0, 0, 0};
  m->SetCellVlad(centres, 2, 30, 0.1, 0.5, ModelProvenance{});
  m->Save(yaml);
  return LearnedModel::Load(yaml);
}


TEST(GatedModel, AGatedImageHasItsBlocksWeightedAndOthersAreUntouched) {
  TempDir tmp;
  std::unique_ptr<LearnedModel> plain = WithVlad(tmp.path() / "plain.yaml");
  const auto blocks = plain->info().GlobalBlocks();
  ASSERT_EQ(blocks.size(), 2u + 4u);  // The colour and tensor part, the half means, 2 x 2 VLAD blocks.
  EXPECT_EQ(blocks[1], std::make_pair(136, 16));
  EXPECT_EQ(blocks[5], std::make_pair(136 + 16 + 3 * 8, 8));
  const std::vector<double> bw = {0.5, 2, 1, 0, 3, 1};
  const std::vector<double> zero(kConditionFeatures, 0.0), one(kConditionFeatures, 1.0);
  std::unique_ptr<LearnedModel> always = LearnedModel::Load(tmp.path() / "plain.yaml");
  always->SetGate("dawn_winter", zero, one, zero, 10, bw, ModelProvenance{});  // Fires on any bright image.
  always->SaveBesideWeights(tmp.path() / "always.yaml");
  std::unique_ptr<LearnedModel> never = LearnedModel::Load(tmp.path() / "plain.yaml");
  never->SetGate("dawn_winter", zero, one, zero, -10, bw, ModelProvenance{});
  const auto loaded = LearnedModel::Load(tmp.path() / "always.yaml");
  EXPECT_EQ(loaded->info().gate_block_weights, bw);
  EXPECT_EQ(loaded->info().gate_condition, "dawn_winter");
  const cv::Mat bright = testing_util::NoiseImage(4, 1.0), dark = testing_util::NoiseImage(4, 0.1);
  EXPECT_TRUE(always->GateFires(bright));
  EXPECT_FALSE(always->GateFires(dark));
  EXPECT_FALSE(never->GateFires(bright));
  EXPECT_NEAR(always->GateProbability(bright), 1 / (1 + std::exp(-10.0)), 1e-12);
  const std::vector<float> g0 = plain->GlobalOfImage(bright), g = always->GlobalOfImage(bright);
  EXPECT_EQ(loaded->GlobalOfImage(bright), g);
  EXPECT_EQ(never->GlobalOfImage(bright), g0);
  EXPECT_EQ(always->GlobalOfImage(dark), plain->GlobalOfImage(dark));  // Dark: not gated.
  double nn = 0;
  for (size_t b = 0; b < blocks.size(); ++b)
    for (int k = 0; k < blocks[b].second; ++k) nn += std::pow(g0[blocks[b].first + k] * bw[b], 2);
  for (size_t b = 0; b < blocks.size(); ++b)
    for (int k = 0; k < blocks[b].second; ++k)
      EXPECT_NEAR(g[blocks[b].first + k], g0[blocks[b].first + k] * bw[b] / std::sqrt(nn), 1e-6) << b << " " << k;
  // Bad gates.
  EXPECT_NE(InputErrorOf([&] { never->SetGate("w", zero, zero, zero, 0, bw, {}); }).find("gate_std"), std::string::npos);
  EXPECT_NE(InputErrorOf([&] { never->SetGate("w", zero, one, {1, 2}, 0, bw, {}); }).find("gate_weights"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { never->SetGate("w", zero, one, zero, 0, {1, 2}, {}); }).find("gate_block_weights"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { never->SetGate("w", zero, one, zero, 0, {1, -1, 1, 1, 1, 1}, {}); })
                .find("gate_block_weights"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { never->SetGate("w", zero, one, zero, std::nan(""), bw, {}); }).find("gate_bias"),
            std::string::npos);
  // A YAML with a gate but no cell VLAD.
  std::string y = ReadFile(tmp.path() / "always.yaml");
  y.replace(y.find("cell_vlad: "), 11, "cell_vlad_was: ");
  WriteFileAtomic(tmp.path() / "novlad.yaml", y);
  EXPECT_NE(InputErrorOf([&] { LearnedModel::Load(tmp.path() / "novlad.yaml"); }).find("novlad.yaml"),
            std::string::npos);
}

// The command on the tiny scene with the committed model: the summer traverse is the gate's
// condition (its rear camera the reference, its front camera the queries), the night traverse
// the other.
TEST(TrainGateCommand, FitsAGateThatTellsTheConditionTheSameForOneAndTwoThreads) {
  TempDir tmp;
  testing_util::GenerateTinyDataset(tmp.path() / "tiny");
  // The committed model: a trained network's halves differ, so weights meant for one half and
  // applied to the other would show in the loss below (a fresh network's do not).
  const fs::path committed = testing_util::SourceDir() / "models" / "janus-features-v12.yaml";
  auto run = [&](int threads, const std::string& out, const fs::path& model) {
    return RunJanus("train gate " + (tmp.path() / "tiny").string() + " --model " + model.string() +
                    " -o " + (tmp.path() / out).string() +
                    " --reference forward_summer/rear --condition overcast_summer --radius 20 --iterations 60 --lr 0.3"
                    " --world scenes/tiny.yaml --threads " + std::to_string(threads));
  };
  const auto one = run(1, "one/g.yaml", committed), two = run(2, "two/g.yaml", committed);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_NE(one.err.find("train gate: descriptors"), std::string::npos) << one.err;  // Progress.
  const Dataset ds = Dataset::Open(tmp.path() / "tiny");
  const int summer = ds.ReadTraverse("forward_summer").num_frames, night = ds.ReadTraverse("backward_night").num_frames;
  EXPECT_NE(one.out.find("fitted on " + std::to_string(2 * summer + night) + " images (" + std::to_string(2 * summer) +
                         " of the condition)"),
            std::string::npos)
      << one.out;
  const auto a = LearnedModel::Load(tmp.path() / "one" / "g.yaml"), b = LearnedModel::Load(tmp.path() / "two" / "g.yaml");
  EXPECT_EQ(a->info().gate_weights, b->info().gate_weights);
  EXPECT_EQ(a->info().gate_block_weights, b->info().gate_block_weights);
  EXPECT_EQ(a->info().gate_condition, "overcast_summer");
  EXPECT_EQ(a->info().gate_training.training_worlds, std::vector<std::string>{"scenes/tiny.yaml"});
  // The gate tells summer from night on the images it was fitted on.
  for (int f = 0; f < summer; ++f) EXPECT_TRUE(a->GateProbability(ds.ReadRgb("forward_summer", "front", f)) > 0.5) << f;
  for (int f = 0; f < night; ++f) EXPECT_FALSE(a->GateProbability(ds.ReadRgb("backward_night", "front", f)) > 0.5) << f;
  // The fit's last loss, recomputed from the written model's own retrieval descriptors: the
  // gated query, halves exchanged, against the plain references, times the length of the
  // weighted descriptor before its normalisation, over the fit's temperature 0.02. So the
  // weights the model applies are the ones the fit chose, for the blocks it chose them for.
  const size_t at = one.out.find(" -> ");
  ASSERT_NE(at, std::string::npos) << one.out;
  const double printed = std::stod(one.out.substr(at + 4));
  const auto plain = LearnedModel::Load(committed);
  const auto blocks = a->info().GlobalBlocks();
  const auto ref_poses = ds.ReadPoses("forward_summer");
  std::vector<std::vector<float>> refs;
  for (int f = 0; f < summer; ++f) refs.push_back(plain->GlobalOfImage(ds.ReadRgb("forward_summer", "rear", f)));
  double loss = 0;
  int queries = 0;
  for (int f = 0; f < summer; ++f) {
    const cv::Mat img = ds.ReadRgb("forward_summer", "front", f);
    ASSERT_TRUE(a->GateFires(img)) << f;
    const std::vector<float> g0 = plain->GlobalOfImage(img);
    double weighted = 0;
    for (size_t b = 0; b < blocks.size(); ++b)
      for (int k = 0; k < blocks[b].second; ++k)
        weighted += std::pow(g0[blocks[b].first + k] * a->info().gate_block_weights[b], 2);
    std::vector<float> g = a->GlobalOfImage(img);
    a->ExchangeHalves(g.data());
    std::vector<double> s(summer);
    bool any = false;
    double top = -1e300;
    for (int r = 0; r < summer; ++r) {
      double d = 0;
      for (size_t k = 0; k < g.size(); ++k) d += static_cast<double>(g[k]) * refs[r][k];
      s[r] = d * std::sqrt(weighted) / 0.02;
      top = std::max(top, s[r]);
    }
    double all = 0, pos = 0;
    for (int r = 0; r < summer; ++r) {
      const double e = std::exp(s[r] - top);
      all += e;
      if ((ds.ReadPoses("forward_summer")[f].world_from_vehicle.translation - ref_poses[r].world_from_vehicle.translation)
              .head<2>()
              .norm() <= 20)
        pos += e, any = true;
    }
    if (!any) continue;
    loss += std::log(all) - std::log(pos);
    ++queries;
  }
  ASSERT_GT(queries, 0);
  EXPECT_NEAR(loss / queries, printed, 2e-4) << "the weights " << testing::PrintToString(a->info().gate_block_weights);
  // Bad input: a model without a cell VLAD; exit 2 naming it, nothing written.
  LearnedModel::Create(testing_util::SmallColourHalfMeanModelInfo(), 3)->Save(tmp.path() / "m" / "plain.yaml");
  const auto bad = run(2, "bad.yaml", tmp.path() / "m" / "plain.yaml");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("plain.yaml"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(tmp.path() / "bad.yaml"));
}

}  // namespace
}  // namespace janus::experiments
