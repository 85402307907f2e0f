// janus train vlad: the spherical k-means against known clusters, the cell VLAD part of a
// model's global descriptor against a hand computation (bright, dark, exchanged, saved and
// loaded), hostile centre files, and the command on the tiny scene (thread-count independent).
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "experiments/train_vlad.h"
#include "matcher/learned_model.h"
#include "tests/experiments/tiny_sweep.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using testing_util::InputErrorOf;
using testing_util::RunJanus;
using testing_util::TempDir;

std::vector<float> Unit(std::vector<float> v) {
  double n = 0;
  for (float x : v) n += static_cast<double>(x) * x;
  n = std::sqrt(n);
  for (float& x : v) x = static_cast<float>(x / n);
  return v;
}

// `per` points around each of `truth`'s unit rows (dims wide), Gaussian noise of `sigma` per
// value, normalised.
std::vector<float> ClusteredPoints(const std::vector<std::vector<float>>& truth, int per, double sigma, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, sigma);
  std::vector<float> out;
  for (int i = 0; i < per; ++i)
    for (const auto& t : truth) {
      std::vector<float> p = t;
      for (float& x : p) x = static_cast<float>(x + normal(rng));
      p = Unit(p);
      out.insert(out.end(), p.begin(), p.end());
    }
  return out;
}

TEST(SphericalKMeans, FindsWellSeparatedClustersTheSameForAnyThreadCount) {
  const int D = 12;
  std::vector<std::vector<float>> truth;
  for (int j = 0; j < 4; ++j) {  // Four orthogonal directions.
    std::vector<float> t(D, 0.f);
    t[3 * j] = 1;
    t[3 * j + 1] = 0.5f;
    truth.push_back(Unit(t));
  }
  const std::vector<float> points = ClusteredPoints(truth, 100, 0.05, 3);
  SphericalKMeansOptions o;
  o.clusters = 4;
  o.restarts = 3;
  const SphericalKMeans one = FitSphericalKMeans(points, D, o, 1), two = FitSphericalKMeans(points, D, o, 2);
  EXPECT_EQ(one.centres, two.centres);
  EXPECT_EQ(one.mean_cosine, two.mean_cosine);
  ASSERT_EQ(one.centres.size(), 4u * D);
  // Each true direction has a centre within cosine 0.995 (noise 0.05 per value over 12 values:
  // a point's cosine to its direction is about 0.985, the mean of 100 much closer).
  for (const auto& t : truth) {
    double best = -1;
    for (int j = 0; j < 4; ++j) {
      double d = 0;
      for (int k = 0; k < D; ++k) d += t[k] * one.centres[j * D + k];
      best = std::max(best, d);
    }
    EXPECT_GT(best, 0.995);
  }
  for (int j = 0; j < 4; ++j) {
    double n = 0;
    for (int k = 0; k < D; ++k) n += one.centres[j * D + k] * one.centres[j * D + k];
    EXPECT_NEAR(n, 1, 1e-6);
  }
  // The mean cosine of a point to its nearest centre, recomputed.
  double mean = 0;
  for (size_t i = 0; i < points.size() / D; ++i) {
    double best = -2;
    for (int j = 0; j < 4; ++j) {
      double d = 0;
      for (int k = 0; k < D; ++k) d += points[i * D + k] * one.centres[j * D + k];
      best = std::max(best, d);
    }
    mean += best;
  }
  EXPECT_NEAR(one.mean_cosine, mean / (points.size() / D), 1e-9);
  EXPECT_GT(one.mean_cosine, 0.97);
  // Bad input.
  std::vector<float> long_point = points;
  long_point[0] *= 2;
  EXPECT_NE(InputErrorOf([&] { FitSphericalKMeans(long_point, D, o, 1); }).find("unit points"), std::string::npos);
  EXPECT_NE(InputErrorOf([&] { FitSphericalKMeans(std::vector<float>(points.begin(), points.begin() + 3 * D), D, o, 1); })
                .find("at least as many points as clusters"),
            std::string::npos);
  o.clusters = 0;
  EXPECT_NE(InputErrorOf([&] { FitSphericalKMeans(points, D, o, 1); }).find("clusters"), std::string::npos);
}

std::vector<float> Centres(int K, int C, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  std::vector<float> out;
  for (int j = 0; j < K; ++j) {
    std::vector<float> c(C);
    for (float& x : c) x = static_cast<float>(normal(rng));
    c = Unit(c);
    out.insert(out.end(), c.begin(), c.end());
  }
  return out;
}

// The VLAD of one half's unit cells by the definition, not normalised across halves.
std::vector<double> HandVlad(const DenseTensor& t, int half, const std::vector<float>& centres, int K, double T) {
  const int C = t.channels;
  std::vector<double> v(static_cast<size_t>(K) * C, 0.0);
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      if ((c < t.cols / 2 ? 0 : 1) != half) continue;
      const float* x = t.Cell(r, c);
      double n = 0;
      for (int k = 0; k < C; ++k) n += static_cast<double>(x[k]) * x[k];
      n = std::sqrt(n);
      std::vector<double> a(K);
      double z = 0;
      for (int j = 0; j < K; ++j) {
        double d = 0;
        for (int k = 0; k < C; ++k) d += x[k] / n * centres[j * C + k];
        z += (a[j] = std::exp(T * d));
      }
      for (int j = 0; j < K; ++j)
        for (int k = 0; k < C; ++k) v[j * C + k] += a[j] / z * (x[k] / n - centres[j * C + k]);
    }
  for (int j = 0; j < K; ++j) {  // Intra-normalised, then the half to unit length.
    double n = 0;
    for (int k = 0; k < C; ++k) n += v[j * C + k] * v[j * C + k];
    for (int k = 0; k < C; ++k) v[j * C + k] /= std::sqrt(n);
  }
  double n = 0;
  for (double x : v) n += x * x;
  for (double& x : v) x /= std::sqrt(n);
  return v;
}


TEST(CellVlad, TheGlobalDescriptorEndsWithTheHalvesVladsAsDefined) {
  TempDir tmp;
  const LearnedModelInfo info = testing_util::SmallColourHalfMeanModelInfo();
  LearnedModel::Create(info, 3)->Save(tmp.path() / "a" / "plain.yaml");
  std::unique_ptr<LearnedModel> plain = LearnedModel::Load(tmp.path() / "a" / "plain.yaml");
  const int K = 3, C = 8;
  const double T = 5, s = 0.3, sd = 1.2;
  const std::vector<float> centres = Centres(K, C, 4);
  ModelProvenance fit;
  fit.command = "janus train vlad (test)";
  fit.training_worlds = {"scenes/train/fit_301.yaml"};
  std::unique_ptr<LearnedModel> with = LearnedModel::Load(tmp.path() / "a" / "plain.yaml");
  with->SetCellVlad(centres, K, T, s, sd, fit);
  with->SaveBesideWeights(tmp.path() / "b" / "vlad.yaml");  // Elsewhere: the weights are copied.
  EXPECT_TRUE(fs::exists(tmp.path() / "b" / "plain.pt"));
  EXPECT_TRUE(fs::exists(tmp.path() / "b" / "vlad.vlad.bin"));
  const std::unique_ptr<LearnedModel> m = LearnedModel::Load(tmp.path() / "b" / "vlad.yaml");
  EXPECT_EQ(m->vlad_centres(), centres);
  EXPECT_EQ(m->info().vlad_training.command, fit.command);
  EXPECT_EQ(m->info().vlad_training.training_worlds, fit.training_worlds);
  const int base = plain->info().GlobalDescriptorDims(), n = 2 * K * C;
  ASSERT_EQ(base, 136 + 16);
  ASSERT_EQ(m->info().GlobalDescriptorDims(), base + n);
  for (const double brightness : {1.0, 0.1}) {  // Bright, then darker than colour_min_luminance.
    const cv::Mat img = testing_util::NoiseImage(7, brightness);
    const bool dark = m->TooDark(img);
    EXPECT_EQ(dark, brightness < 0.5);
    const DenseTensor t = m->Extract(img);
    const TensorView view = t.View();
    const std::vector<float> g = m->GlobalOfImage(img, &view), g0 = plain->GlobalOfImage(img);
    ASSERT_EQ(static_cast<int>(g.size()), base + n);
    EXPECT_EQ(m->GlobalOfImage(img), g);  // The tensor given or computed: the same.
    // [g0, scale [left, right] / sqrt(2)] / its norm; g0 has unit length.
    const double scale = dark ? sd : s, norm = std::sqrt(1 + scale * scale);
    for (int k = 0; k < base; ++k) EXPECT_NEAR(g[k], g0[k] / norm, 1e-6) << k;
    for (int h = 0; h < 2; ++h) {
      const std::vector<double> v = HandVlad(t, h, centres, K, T);
      for (int k = 0; k < K * C; ++k)
        EXPECT_NEAR(g[base + h * K * C + k], scale * v[k] / std::sqrt(2.0) / norm, 1e-5) << h << " " << k;
    }
    // Opposing views: the halves' VLADs change places with the rest's halves.
    std::vector<float> x = g, x0 = g0;
    m->ExchangeHalves(x.data());
    plain->ExchangeHalves(x0.data());
    for (int k = 0; k < base; ++k) EXPECT_NEAR(x[k], x0[k] / norm, 1e-6) << k;
    for (int k = 0; k < K * C; ++k) {
      EXPECT_EQ(x[base + k], g[base + K * C + k]);
      EXPECT_EQ(x[base + K * C + k], g[base + k]);
    }
    EXPECT_EQ(with->GlobalOfImage(img), g);  // Before and after Save / Load.
  }
  // Bad input to SetCellVlad.
  std::vector<float> long_centre = centres;
  long_centre[0] += 1;
  EXPECT_NE(InputErrorOf([&] { plain->SetCellVlad(long_centre, K, T, s, sd, fit); }).find("unit length"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { plain->SetCellVlad(centres, K + 1, T, s, sd, fit); }).find("clusters x channels"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { plain->SetCellVlad(centres, K, 0, s, sd, fit); }).find("cell_vlad_temperature"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { plain->SetCellVlad(centres, K, T, 0, sd, fit); }).find("cell_vlad_scale"),
            std::string::npos);
  // Only a facade_colour head has halves to describe.
  LearnedModel::Create(testing_util::TinyLearnedModel(), 5)->Save(tmp.path() / "c" / "mean.yaml");
  const auto mean_head = LearnedModel::Load(tmp.path() / "c" / "mean.yaml");
  EXPECT_NE(InputErrorOf([&] { mean_head->SetCellVlad(Centres(2, 32, 1), 2, T, s, sd, fit); }).find("cell_vlad"),
            std::string::npos);
}

TEST(CellVlad, AHostileCentreFileIsAnInputErrorNamingIt) {
  TempDir tmp;
  std::unique_ptr<LearnedModel> model = LearnedModel::Create(testing_util::SmallColourHalfMeanModelInfo(), 3);
  model->SetCellVlad(Centres(2, 8, 9), 2, 30, 0.1, 0.5, ModelProvenance{});
  const fs::path yaml = tmp.path() / "v.yaml", bin = tmp.path() / "v.vlad.bin";
  model->Save(yaml);
  const std::string bytes = ReadFile(bin), yaml_text = ReadFile(yaml);
  ASSERT_EQ(bytes.size(), 2u * 8 * 4);
  auto load_error = [&] { return InputErrorOf([&] { LearnedModel::Load(yaml); }); };
  EXPECT_EQ(load_error(), "");
  WriteFileAtomic(bin, bytes.substr(0, bytes.size() - 5));  // Truncated.
  EXPECT_NE(load_error().find(bin.string() + ": the cell VLAD centres of"), std::string::npos) << load_error();
  std::string flipped = bytes;
  flipped[9] ^= 1;  // Same size, other contents.
  WriteFileAtomic(bin, flipped);
  EXPECT_NE(load_error().find("cell_vlad_id"), std::string::npos) << load_error();
  // A NaN or a centre that is not of unit length, with a YAML that names those bytes.
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), 3.0f}) {
    std::string b = bytes;
    std::memcpy(b.data() + 4, &bad, sizeof bad);
    WriteFileAtomic(bin, b);
    std::string y = yaml_text;
    const std::string old_id = LearnedWeightsId(bytes), new_id = LearnedWeightsId(b);
    y.replace(y.find(old_id), old_id.size(), new_id);
    WriteFileAtomic(yaml, y);
    EXPECT_NE(load_error().find("unit length"), std::string::npos) << load_error();
  }
  WriteFileAtomic(bin, bytes);
  auto with_line = [&](const std::string& from, const std::string& to) {
    std::string y = yaml_text;
    y.replace(y.find(from), from.size(), to);
    WriteFileAtomic(yaml, y);
  };
  with_line("cell_vlad: v.vlad.bin", "cell_vlad: ../v.vlad.bin");
  EXPECT_NE(load_error().find("cell_vlad"), std::string::npos) << load_error();
  with_line("cell_vlad_clusters: 2", "cell_vlad_clusters: 5000");
  EXPECT_NE(load_error().find("cell_vlad_clusters"), std::string::npos) << load_error();
  with_line("cell_vlad_dark_scale: 0.5", "cell_vlad_dark_scale: -1");
  EXPECT_NE(load_error().find("cell_vlad_dark_scale"), std::string::npos) << load_error();
  fs::remove(bin);
  WriteFileAtomic(yaml, yaml_text);
  EXPECT_NE(load_error().find(bin.string()), std::string::npos) << load_error();
}

// The command on the tiny scene: a fresh small colour model (the centres need cells, not good
// ones), the summer traverse's rear camera.
TEST(TrainVladCommand, WritesALoadableModelTheSameForOneAndTwoThreads) {
  TempDir tmp;
  testing_util::GenerateTinyDataset(tmp.path() / "tiny");
  LearnedModel::Create(testing_util::SmallColourHalfMeanModelInfo(), 3)->Save(tmp.path() / "m" / "colour.yaml");
  auto run = [&](int threads, const std::string& out, const std::string& model = "colour.yaml") {
    return RunJanus("train vlad " + (tmp.path() / "tiny").string() + " --model " + (tmp.path() / "m" / model).string() +
                    " -o " + (tmp.path() / out).string() +
                    " --camera forward_summer/rear --camera backward_night/front --clusters 4 --samples 2000"
                    " --world scenes/tiny.yaml --threads " + std::to_string(threads));
  };
  const auto one = run(1, "one/v.yaml"), two = run(2, "two/v.yaml");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const Dataset ds = Dataset::Open(tmp.path() / "tiny");
  const long frames = ds.ReadTraverse("forward_summer").num_frames + ds.ReadTraverse("backward_night").num_frames;
  EXPECT_NE(one.out.find("of " + std::to_string(frames) + " frames"), std::string::npos) << one.out;
  EXPECT_NE(one.err.find("train vlad: cells"), std::string::npos) << one.err;  // Progress.
  EXPECT_EQ(ReadFile(tmp.path() / "one" / "v.vlad.bin"), ReadFile(tmp.path() / "two" / "v.vlad.bin"));
  const std::unique_ptr<LearnedModel> m = LearnedModel::Load(tmp.path() / "one" / "v.yaml");
  EXPECT_EQ(m->info().cell_vlad_clusters, 4);
  EXPECT_EQ(m->info().cell_vlad_dark_scale, 0.5);
  EXPECT_EQ(m->info().GlobalDescriptorDims(), 152 + 2 * 4 * 8);
  EXPECT_EQ(m->info().vlad_training.training_worlds, std::vector<std::string>{"scenes/tiny.yaml"});
  EXPECT_NE(m->info().vlad_training.command.find("janus train vlad"), std::string::npos);
  const cv::Mat img = ds.ReadRgb("backward_night", "front", 2);
  const std::vector<float> g = m->GlobalOfImage(img);
  double norm = 0;
  for (float x : g) norm += static_cast<double>(x) * x;
  EXPECT_NEAR(norm, 1, 1e-5);
  // Bad input: exit 2, the option or the model named, nothing written.
  const auto bad = RunJanus("train vlad " + (tmp.path() / "tiny").string() + " --model " +
                            (tmp.path() / "m" / "colour.yaml").string() + " -o " + (tmp.path() / "bad.yaml").string() +
                            " --camera forward_summer");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--camera 'forward_summer'"), std::string::npos) << bad.err;
  const auto too_many = RunJanus("train vlad " + (tmp.path() / "tiny").string() + " --model " +
                                 (tmp.path() / "m" / "colour.yaml").string() + " -o " +
                                 (tmp.path() / "bad.yaml").string() + " --samples 2000000");
  EXPECT_EQ(too_many.exit_code, 2);
  EXPECT_NE(too_many.err.find("samples"), std::string::npos) << too_many.err;
  LearnedModel::Create(testing_util::TinyLearnedModel(), 5)->Save(tmp.path() / "m" / "mean.yaml");
  const auto mean_head = run(2, "bad.yaml", "mean.yaml");
  EXPECT_EQ(mean_head.exit_code, 2);
  EXPECT_NE(mean_head.err.find("mean.yaml: global_head tensor_mean"), std::string::npos) << mean_head.err;
  EXPECT_FALSE(fs::exists(tmp.path() / "bad.yaml"));
}

}  // namespace
}  // namespace janus::experiments
