// janus train vlad: the spherical k-means against known clusters, the cell VLAD part of a
// model's global descriptor against a hand computation (bright, dark, exchanged, saved and
// loaded), hostile centre files, and the command on the tiny scene (thread-count independent).
// janus train vlad-projection: principal axes against known ones, the VLAD context of the cells
// against its definition, hostile projection files, and the command on the tiny scene.
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <tuple>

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

// Points spread along known orthogonal axes with known variances, plus small isotropic noise.
std::vector<float> AnisotropicPoints(const std::vector<std::vector<double>>& axes, const std::vector<double>& sd,
                                     int n, double noise, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  const size_t D = axes[0].size();
  std::vector<float> out;
  for (int i = 0; i < n; ++i) {
    std::vector<double> p(D, 0.5);  // An offset the mean must take out.
    for (size_t a = 0; a < axes.size(); ++a) {
      const double z = sd[a] * normal(rng);
      for (size_t k = 0; k < D; ++k) p[k] += z * axes[a][k];
    }
    for (double& x : p) x += noise * normal(rng);
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

double AxisDot(const PrincipalAxes& pa, int p, const std::vector<double>& axis) {
  double d = 0;
  for (size_t k = 0; k < axis.size(); ++k) d += pa.axes[p * axis.size() + k] * axis[k];
  return d;
}

TEST(PrincipalAxes, RecoverKnownAxesFromTheGramAndTheScatterMatrix) {
  for (const auto& [D, n] : {std::pair{40, 30}, std::pair{6, 2000}}) {  // n <= D: Gram; n > D: scatter.
    std::vector<std::vector<double>> axes(2, std::vector<double>(D, 0.0));
    for (int k = 0; k < D; ++k) axes[0][k] = (k % 2 ? 1.0 : -1.0) / std::sqrt(static_cast<double>(D));
    axes[1][0] = axes[1][1] = 1 / std::sqrt(2.0);  // Orthogonal to the first.
    const std::vector<float> points = AnisotropicPoints(axes, {3, 1}, n, 0.01, 7);
    const PrincipalAxes one = FitPrincipalAxes(points, D, 2, 1), two = FitPrincipalAxes(points, D, 2, 2);
    EXPECT_EQ(one.axes, two.axes) << D;
    EXPECT_EQ(one.mean, two.mean) << D;
    ASSERT_EQ(one.axes.size(), 2u * D);
    // Both fitted axes lie in the known plane, and each is the known one up to sign and up to what
    // the sample's correlation of the two mixes in (about 1 / sqrt(n)), the larger variance first.
    for (int p = 0; p < 2; ++p)
      EXPECT_GT(std::pow(AxisDot(one, p, axes[0]), 2) + std::pow(AxisDot(one, p, axes[1]), 2), 0.999) << D << " " << p;
    EXPECT_GT(std::abs(AxisDot(one, 0, axes[0])), n < 100 ? 0.99 : 0.999) << D;
    EXPECT_GT(std::abs(AxisDot(one, 1, axes[1])), n < 100 ? 0.95 : 0.99) << D;
    for (int p = 0; p < 2; ++p) {
      double nn = 0, top = 0;
      for (int k = 0; k < D; ++k) {
        const double x = one.axes[p * D + k];
        nn += x * x;
        if (std::abs(x) > std::abs(top)) top = x;
      }
      EXPECT_NEAR(nn, 1, 1e-5);
      EXPECT_GT(top, 0);  // The sign: the largest component positive.
    }
    // Variances 9 and 1 (sample estimates: within 25 % at 30 points, 10 % at 2000).
    const double tol = n < 100 ? 0.25 : 0.1;
    EXPECT_NEAR(one.variances[0], 9, 9 * tol) << D;
    EXPECT_NEAR(one.variances[1], 1, 1 * tol) << D;
    EXPECT_GT(one.explained, 0.99) << D;
    for (int k = 0; k < D; ++k) EXPECT_NEAR(one.mean[k], 0.5, n < 100 ? 1.5 : 0.2) << k;
  }
  const std::vector<float> p = {1, 2, 3, 4, 5, 7};
  EXPECT_NE(InputErrorOf([&] { FitPrincipalAxes(p, 3, 2, 1); }).find("1 <= axes <= min(dims, points - 1)"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { FitPrincipalAxes(p, 4, 1, 1); }).find("whole points"), std::string::npos);
  EXPECT_NE(InputErrorOf([&] { FitPrincipalAxes({1, 2, 3}, 3, 1, 1); }).find("at least 2 points"), std::string::npos);
  std::vector<float> nan = p;
  nan[4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(InputErrorOf([&] { FitPrincipalAxes(nan, 3, 1, 1); }).find("finite"), std::string::npos);
}

// A small colour model with both cell context parts and a cell VLAD of K centres.
std::unique_ptr<LearnedModel> ContextModel(int K) {
  LearnedModelInfo info = testing_util::SmallColourHalfMeanModelInfo();
  info.cell_context_weight = 0.1;
  info.cell_half_mean_weight = 0.3;
  std::unique_ptr<LearnedModel> m = LearnedModel::Create(info, 3);
  m->SetCellVlad(Centres(K, info.channels, 4), K, 5, 0.1, 0.5, ModelProvenance{});
  return m;
}

// `dims` orthonormal axes of length n (Gram-Schmidt of seeded Gaussian rows) and a mean.
std::pair<std::vector<float>, std::vector<float>> Projection(int n, int dims, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  std::vector<std::vector<double>> rows;
  for (int p = 0; p < dims; ++p) {
    std::vector<double> r(n);
    for (double& x : r) x = normal(rng);
    for (const auto& q : rows) {
      double d = 0;
      for (int k = 0; k < n; ++k) d += r[k] * q[k];
      for (int k = 0; k < n; ++k) r[k] -= d * q[k];
    }
    double nn = 0;
    for (double x : r) nn += x * x;
    for (double& x : r) x /= std::sqrt(nn);
    rows.push_back(r);
  }
  std::vector<float> mean(n), axes;
  for (float& x : mean) x = static_cast<float>(0.05 * normal(rng));
  for (const auto& r : rows)
    for (double x : r) axes.push_back(static_cast<float>(x));
  return {mean, axes};
}

double Cos(const float* a, const float* b, int n) {
  double ab = 0, aa = 0, bb = 0;
  for (int k = 0; k < n; ++k) ab += static_cast<double>(a[k]) * b[k], aa += static_cast<double>(a[k]) * a[k],
                              bb += static_cast<double>(b[k]) * b[k];
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0;
}

TEST(VladContext, EveryCellCarriesItsHalfsProjectedVladAsDefined) {
  TempDir tmp;
  const int K = 3, C = 8, P = 5;
  const double u = 0.2, w = 0.1, v = 0.3;
  std::unique_ptr<LearnedModel> plain = ContextModel(K);
  const auto [mean, axes] = Projection(K * C, P, 11);
  ModelProvenance fit;
  fit.command = "janus train vlad-projection (test)";
  std::unique_ptr<LearnedModel> m = ContextModel(K);
  m->SetVladProjection(mean, axes, P, u, fit);
  m->SaveBesideWeights(tmp.path() / "p.yaml");
  EXPECT_TRUE(fs::exists(tmp.path() / "p.vladproj.bin"));
  const std::unique_ptr<LearnedModel> loaded = LearnedModel::Load(tmp.path() / "p.yaml");
  EXPECT_EQ(loaded->info().cell_vlad_projection_dims, P);
  EXPECT_EQ(loaded->info().cell_vlad_context_weight, u);
  EXPECT_EQ(loaded->info().vlad_projection_training.command, fit.command);
  // The half VLADs by the definition (HandVlad on the network's cells alone).
  const cv::Mat a = testing_util::NoiseImage(7, 1.0), b = testing_util::NoiseImage(8, 1.0),
                dark = testing_util::NoiseImage(9, 0.1);
  const DenseTensor t0 = plain->Extract(a);
  DenseTensor cells(t0.rows, t0.cols, C, t0.stride);
  for (int i = 0; i < t0.rows * t0.cols; ++i) std::copy_n(t0.data.data() + i * t0.channels, C, cells.data.data() + i * C);
  const std::vector<float> halves = m->HalfCellVlads(t0.View());
  ASSERT_EQ(halves.size(), 2u * K * C);
  for (int h = 0; h < 2; ++h) {
    const std::vector<double> hand = HandVlad(cells, h, m->vlad_centres(), K, 5);
    for (int k = 0; k < K * C; ++k) EXPECT_NEAR(halves[h * K * C + k], hand[k], 1e-5) << h << " " << k;
  }
  // The projected VLAD of each half, by hand.
  auto projected = [&](const std::vector<float>& hv, int h) {
    std::vector<double> y(P, 0.0);
    double yy = 0;
    for (int p = 0; p < P; ++p) {
      for (int k = 0; k < K * C; ++k) y[p] += axes[p * K * C + k] * (hv[h * K * C + k] - mean[k]);
      yy += y[p] * y[p];
    }
    for (double& x : y) x /= std::sqrt(yy);
    return y;
  };
  for (const cv::Mat* img : {&a, &b, &dark}) {
    const DenseTensor t = m->Extract(*img), base = plain->Extract(*img);
    EXPECT_EQ(loaded->Extract(*img).data, t.data);  // Saved and loaded: the same tensor.
    ASSERT_EQ(t.channels, base.channels + P);
    EXPECT_EQ(t.keypoint_channels, C);
    const std::vector<float> hv = m->HalfCellVlads(t.View());
    for (int r = 0; r < t.rows; ++r)
      for (int c = 0; c < t.cols; ++c) {
        const float* x = t.Cell(r, c);
        const float* x0 = base.Cell(r, c);
        for (int k = 0; k < base.channels; ++k) ASSERT_EQ(x[k], x0[k]);  // The rest as without the key.
        double n = 0;
        for (int k = 0; k < C; ++k) n += static_cast<double>(x[k]) * x[k];
        n = std::sqrt(n);
        const std::vector<double> y = projected(hv, c < t.cols / 2 ? 0 : 1);
        for (int p = 0; p < P; ++p)
          EXPECT_NEAR(x[base.channels + p], n * std::sqrt(u / (1 - w - v)) * y[p], 1e-4 * n) << r << " " << c << " " << p;
      }
  }
  // The cosine of two cells of two bright images: the weighted parts over 1 + u.
  const DenseTensor ta = m->Extract(a), tb = m->Extract(b);
  const int bins = ta.channels - C - C - P;
  for (const auto& [ca, cb] : {std::pair{0, ta.cols - 1}, std::pair{3, 2}}) {
    const float* x = ta.Cell(1, ca);
    const float* y = tb.Cell(2, cb);
    const double expected = ((1 - w - v) * Cos(x, y, C) + w * Cos(x + C, y + C, bins) +
                             v * Cos(x + C + bins, y + C + bins, C) + u * Cos(x + 2 * C + bins, y + 2 * C + bins, P)) /
                            (1 + u);
    EXPECT_NEAR(Cos(x, y, ta.channels), expected, 1e-5) << ca << " " << cb;
  }
  // Bad input to SetVladProjection.
  std::vector<float> long_axis = axes;
  long_axis[0] += 1;
  EXPECT_NE(InputErrorOf([&] { plain->SetVladProjection(mean, long_axis, P, u, fit); }).find("unit length"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { plain->SetVladProjection(mean, axes, P + 1, u, fit); }).find("clusters x channels"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { plain->SetVladProjection(mean, axes, P, 1.5, fit); }).find("cell_vlad_context_weight"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { plain->SetVladProjection(mean, axes, P, 0, fit); }).find("0 < weight <= 1"),
            std::string::npos);
  std::unique_ptr<LearnedModel> no_vlad = LearnedModel::Create(testing_util::SmallColourHalfMeanModelInfo(), 3);
  EXPECT_NE(InputErrorOf([&] { no_vlad->SetVladProjection(mean, axes, P, u, fit); }).find("cell_vlad_context_weight"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { no_vlad->HalfCellVlads(t0.View()); }).find("cell_vlad"), std::string::npos);
}

TEST(VladContext, AHostileProjectionFileIsAnInputErrorNamingIt) {
  TempDir tmp;
  const int K = 2, C = 8, P = 3;
  std::unique_ptr<LearnedModel> model = ContextModel(K);
  const auto [mean, axes] = Projection(K * C, P, 5);
  model->SetVladProjection(mean, axes, P, 0.05, ModelProvenance{});
  const fs::path yaml = tmp.path() / "v.yaml", bin = tmp.path() / "v.vladproj.bin";
  model->Save(yaml);
  const std::string bytes = ReadFile(bin), yaml_text = ReadFile(yaml);
  ASSERT_EQ(bytes.size(), (1u + P) * K * C * 4);
  auto load_error = [&] { return InputErrorOf([&] { LearnedModel::Load(yaml); }); };
  EXPECT_EQ(load_error(), "");
  WriteFileAtomic(bin, bytes.substr(0, bytes.size() - 7));  // Truncated.
  EXPECT_NE(load_error().find(bin.string() + ": the cell VLAD projection of"), std::string::npos) << load_error();
  std::string flipped = bytes;
  flipped[21] ^= 1;  // Same size, other contents.
  WriteFileAtomic(bin, flipped);
  EXPECT_NE(load_error().find("cell_vlad_projection_id"), std::string::npos) << load_error();
  // A NaN in the mean, an axis that is not of unit length: with a YAML that names those bytes.
  for (const auto& [at, bad, what] : {std::tuple{4, std::numeric_limits<float>::quiet_NaN(), "not finite"},
                                      std::tuple{K * C * 4 + 8, 3.0f, "unit length"}}) {
    std::string b = bytes;
    std::memcpy(b.data() + at, &bad, sizeof bad);
    WriteFileAtomic(bin, b);
    std::string y = yaml_text;
    const std::string old_id = LearnedWeightsId(bytes), new_id = LearnedWeightsId(b);
    y.replace(y.find(old_id), old_id.size(), new_id);
    WriteFileAtomic(yaml, y);
    EXPECT_NE(load_error().find(what), std::string::npos) << load_error();
  }
  WriteFileAtomic(bin, bytes);
  auto with_line = [&](const std::string& from, const std::string& to) {
    std::string y = yaml_text;
    ASSERT_NE(y.find(from), std::string::npos) << from;
    y.replace(y.find(from), from.size(), to);
    WriteFileAtomic(yaml, y);
  };
  with_line("cell_vlad_projection: v.vladproj.bin", "cell_vlad_projection: ../v.vladproj.bin");
  EXPECT_NE(load_error().find("cell_vlad_projection"), std::string::npos) << load_error();
  with_line("cell_vlad_projection_dims: 3", "cell_vlad_projection_dims: 100");  // More than K x C.
  EXPECT_NE(load_error().find("cell_vlad_projection_dims"), std::string::npos) << load_error();
  with_line("cell_vlad_context_weight: 0.05", "cell_vlad_context_weight: 2");
  EXPECT_NE(load_error().find("cell_vlad_context_weight"), std::string::npos) << load_error();
  fs::remove(bin);
  WriteFileAtomic(yaml, yaml_text);
  EXPECT_NE(load_error().find(bin.string()), std::string::npos) << load_error();
}

// The command on the tiny scene: a fresh small model with a cell VLAD (the axes need VLADs, not
// good ones).
TEST(TrainVladProjectionCommand, WritesALoadableModelTheSameForOneAndTwoThreads) {
  TempDir tmp;
  testing_util::GenerateTinyDataset(tmp.path() / "tiny");
  ContextModel(2)->Save(tmp.path() / "m" / "vlad.yaml");
  LearnedModel::Create(testing_util::SmallColourHalfMeanModelInfo(), 3)->Save(tmp.path() / "m" / "plain.yaml");
  auto run = [&](int threads, const std::string& out, const std::string& model = "vlad.yaml",
                 const std::string& extra = "") {
    return RunJanus("train vlad-projection " + (tmp.path() / "tiny").string() + " --model " +
                    (tmp.path() / "m" / model).string() + " -o " + (tmp.path() / out).string() +
                    " --camera forward_summer/rear --camera backward_night/front --dims 4 --weight 0.1 --samples 12"
                    " --world scenes/tiny.yaml --threads " + std::to_string(threads) + extra);
  };
  const auto one = run(1, "one/v.yaml"), two = run(2, "two/v.yaml");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_NE(one.err.find("train vlad-projection: frames"), std::string::npos) << one.err;  // Progress.
  EXPECT_EQ(ReadFile(tmp.path() / "one" / "v.vladproj.bin"), ReadFile(tmp.path() / "two" / "v.vladproj.bin"));
  const std::unique_ptr<LearnedModel> m = LearnedModel::Load(tmp.path() / "one" / "v.yaml");
  EXPECT_EQ(m->info().cell_vlad_projection_dims, 4);
  EXPECT_EQ(m->info().cell_vlad_context_weight, 0.1);
  EXPECT_EQ(m->info().vlad_projection_training.training_worlds, std::vector<std::string>{"scenes/tiny.yaml"});
  // The frames used: every step-th of the list (forward_summer/rear, then backward_night/front),
  // step = ceil(frames / (samples / 2)).
  const Dataset ds = Dataset::Open(tmp.path() / "tiny");
  std::vector<std::pair<std::string, std::string>> list;
  std::vector<int> index;
  for (const auto& [t, c] : {std::pair{"forward_summer", "rear"}, std::pair{"backward_night", "front"}})
    for (int f = 0; f < ds.ReadTraverse(t).num_frames; ++f) list.push_back({t, c}), index.push_back(f);
  const long frames = static_cast<long>(list.size()), step = (frames + 5) / 6;
  std::vector<std::vector<float>> used;
  for (long i = 0; i < frames; i += step) {
    const std::vector<float> hv = m->HalfCellVlads(m->Extract(ds.ReadRgb(list[i].first, list[i].second, index[i])).View());
    used.emplace_back(hv.begin(), hv.begin() + 16);
    used.emplace_back(hv.begin() + 16, hv.end());
  }
  EXPECT_NE(one.out.find("from " + std::to_string(used.size()) + " half VLADs of " + std::to_string(used.size() / 2) +
                         " frames, 4 axes"),
            std::string::npos)
      << one.out;
  const auto& proj = m->vlad_projection();
  const int kc = 2 * 8;
  ASSERT_EQ(proj.size(), 5u * kc);
  for (int k = 0; k < kc; ++k) {  // The mean of the halves used.
    double mean = 0;
    for (const auto& h : used) mean += h[k];
    EXPECT_NEAR(proj[k], mean / static_cast<double>(used.size()), 1e-5) << k;
  }
  for (int p = 0; p < 4; ++p)  // Orthonormal axes.
    for (int q = 0; q < 4; ++q) {
      double d = 0;
      for (int k = 0; k < kc; ++k) d += static_cast<double>(proj[(p + 1) * kc + k]) * proj[(q + 1) * kc + k];
      EXPECT_NEAR(d, p == q ? 1 : 0, 1e-5) << p << " " << q;
    }
  // The variance they keep is the one printed, and at least the 4 / (n - 1) any 4 leading axes of
  // n points keep.
  double total = 0, kept = 0;
  for (const auto& h : used) {
    for (int k = 0; k < kc; ++k) total += std::pow(h[k] - proj[k], 2);
    for (int p = 0; p < 4; ++p) {
      double d = 0;
      for (int k = 0; k < kc; ++k) d += proj[(p + 1) * kc + k] * (h[k] - proj[k]);
      kept += d * d;
    }
  }
  const size_t at = one.out.find("4 axes keep ");
  ASSERT_NE(at, std::string::npos) << one.out;
  EXPECT_NEAR(std::stod(one.out.substr(at + 12)), kept / total, 1e-3);
  EXPECT_GE(kept / total, 4.0 / static_cast<double>(used.size() - 1) - 1e-6);
  // Bad input: exit 2, the option or the model named, nothing written.
  const auto no_vlad = run(2, "bad.yaml", "plain.yaml");
  EXPECT_EQ(no_vlad.exit_code, 2);
  EXPECT_NE(no_vlad.err.find("plain.yaml: no cell_vlad"), std::string::npos) << no_vlad.err;
  const auto dims = run(2, "bad.yaml", "vlad.yaml", " --dims 0");
  EXPECT_EQ(dims.exit_code, 2);
  EXPECT_NE(dims.err.find("dims"), std::string::npos) << dims.err;
  const auto weight = run(2, "bad.yaml", "vlad.yaml", " --weight 0");
  EXPECT_EQ(weight.exit_code, 2);
  EXPECT_NE(weight.err.find("weight"), std::string::npos) << weight.err;
  EXPECT_FALSE(fs::exists(tmp.path() / "bad.yaml"));
}

}  // namespace
}  // namespace janus::experiments
