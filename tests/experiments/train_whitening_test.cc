// janus train whitening: the fit's algebra against its definition, a nuisance it must see
// through on synthetic places, the model's retrieval descriptor against a hand computation,
// hostile whitening files, and the command on the tiny scene (thread-count independent).
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "core/dataset.h"
#include "core/error.h"
#include "core/io.h"
#include "experiments/train_whitening.h"
#include "matcher/learned_features.h"
#include "matcher/learned_model.h"
#include "tests/experiments/tiny_sweep.h"
#include "tests/test_util.h"

namespace janus::experiments {
namespace {

namespace fs = std::filesystem;
using testing_util::InputErrorOf;
using testing_util::RunJanus;
using testing_util::TempDir;

// Places 10 m apart on a line, each a random code of D values. An image shows its place's
// code plus a little noise and a nuisance along one fixed direction with a random signed size
// per image (what moves every descriptor the same way by a different amount, as a lighting
// does): the cosine ranks by the nuisance (hubs), the whitening sees through it.
WhiteningSet NuisanceSet(uint64_t seed, int places, int D, double nuisance) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(D);
  u(0) = 1;  // The nuisance's direction, the same in every set.
  WhiteningSet s;
  s.name = "synthetic " + std::to_string(seed);
  s.reference.resize(places, D);
  s.query.resize(places, D);
  for (int i = 0; i < places; ++i) {
    Eigen::VectorXd code(D);
    for (int k = 0; k < D; ++k) code(k) = normal(rng);
    code(0) = 0;
    code.normalize();
    Eigen::VectorXd r = code, q = code;
    for (int k = 0; k < D; ++k) r(k) += 0.05 * normal(rng), q(k) += 0.05 * normal(rng);
    r += nuisance * normal(rng) * u;
    q += nuisance * normal(rng) * u;
    s.reference.row(i) = r.normalized().transpose();
    s.query.row(i) = q.normalized().transpose();
    s.reference_xy.push_back({10.0 * i, 0});
    s.query_xy.push_back({10.0 * i, 0});
  }
  return s;
}

// The share of queries whose most similar reference (cosine of the rows) is their own place.
double TopOneRecall(const Eigen::MatrixXd& reference, const Eigen::MatrixXd& query) {
  int hits = 0;
  for (long q = 0; q < query.rows(); ++q) {
    Eigen::Index best = 0;
    (reference * query.row(q).transpose()).maxCoeff(&best);
    hits += best == q;
  }
  return static_cast<double>(hits) / query.rows();
}

TEST(FitWhitening, WhitensThePositivesDifferencesAndOrdersTheRestByVariance) {
  const std::vector<WhiteningSet> sets = {NuisanceSet(1, 40, 6, 2.0), NuisanceSet(2, 40, 6, 2.0)};
  WhiteningFitOptions o;
  o.radius_m = 15;  // Each query's own place and both neighbours: three positives.
  o.shrinkage = 0.3;
  o.dims = 6;
  const Whitening w = FitWhitening(sets, o);
  // The definition, computed here the long way.
  const int D = 6;
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(D);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(D, D);
  long n = 0, positives = 0;
  for (const WhiteningSet& s : sets) {
    for (long i = 0; i < s.reference.rows(); ++i) mean += s.reference.row(i).transpose() + s.query.row(i).transpose();
    n += 2 * s.reference.rows();
    for (long q = 0; q < s.query.rows(); ++q)
      for (long r = 0; r < s.reference.rows(); ++r)
        if (std::abs(s.query_xy[q].x() - s.reference_xy[r].x()) <= 15) {
          const Eigen::VectorXd d = (s.query.row(q) - s.reference.row(r)).transpose();
          c += d * d.transpose();
          ++positives;
        }
  }
  mean /= n;
  c /= positives;
  c = 0.7 * c + 0.3 * c.trace() / D * Eigen::MatrixXd::Identity(D, D);
  EXPECT_EQ(w.positives, positives);
  EXPECT_EQ(positives, 2 * (40 * 3 - 2));
  EXPECT_LT((w.mean - mean).norm(), 1e-12);
  // P C' P^T = I: what varies between two views of a place has unit variance every way.
  EXPECT_LT((w.projection * c * w.projection.transpose() - Eigen::MatrixXd::Identity(D, D)).norm(), 1e-9);
  // The centred descriptors' covariance after P is diagonal, largest first.
  Eigen::MatrixXd cx = Eigen::MatrixXd::Zero(D, D);
  for (const WhiteningSet& s : sets)
    for (const Eigen::MatrixXd* g : {&s.reference, &s.query}) {
      const Eigen::MatrixXd y = (g->rowwise() - mean.transpose()) * w.projection.transpose();
      cx += y.transpose() * y;
    }
  cx /= n;
  for (int i = 0; i < D; ++i) {
    for (int j = 0; j < D; ++j)
      if (i != j) EXPECT_NEAR(cx(i, j), 0, 1e-9) << i << " " << j;
    if (i > 0) EXPECT_GE(cx(i - 1, i - 1), cx(i, i)) << i;
  }
  // Each row's largest entry is positive; fewer dims keep the leading rows.
  for (int r = 0; r < D; ++r) {
    Eigen::Index at = 0;
    w.projection.row(r).cwiseAbs().maxCoeff(&at);
    EXPECT_GT(w.projection(r, at), 0) << r;
  }
  o.dims = 2;
  const Whitening two = FitWhitening(sets, o);
  EXPECT_LT((two.projection - w.projection.topRows(2)).norm(), 1e-9);
}

TEST(FitWhitening, SeesThroughANuisanceOnPlacesItWasNotFittedOn) {
  WhiteningFitOptions o;
  o.radius_m = 5;  // Only a query's own place.
  o.shrinkage = 0.01;
  o.dims = 16;
  const Whitening w = FitWhitening({NuisanceSet(10, 60, 16, 3.0), NuisanceSet(11, 60, 16, 3.0)}, o);
  const WhiteningSet test = NuisanceSet(12, 60, 16, 3.0);  // Other places.
  const double before = TopOneRecall(test.reference, test.query);
  const double after = TopOneRecall(ApplyWhitening(w, test.reference), ApplyWhitening(w, test.query));
  EXPECT_LT(before, 0.6) << before;  // Measured 0.467: the nuisance's hubs.
  EXPECT_GE(after, 0.95) << after;   // Measured 1.0.
  const Eigen::MatrixXd unit = ApplyWhitening(w, test.query);
  for (long i = 0; i < unit.rows(); ++i) EXPECT_NEAR(unit.row(i).norm(), 1, 1e-12);
}

TEST(FitWhitening, RefusesInputItCannotFit) {
  const WhiteningSet good = NuisanceSet(3, 10, 4, 1.0);
  WhiteningFitOptions o;
  o.dims = 4;
  EXPECT_NE(InputErrorOf([&] { FitWhitening({}, o); }).find("no descriptor sets"), std::string::npos);
  WhiteningSet narrow = good;
  narrow.query = narrow.query.leftCols(3).eval();
  EXPECT_NE(InputErrorOf([&] { FitWhitening({good, narrow}, o); }).find("synthetic 3"), std::string::npos);
  WhiteningSet far = good;
  for (auto& p : far.query_xy) p.y() = 1000;
  EXPECT_NE(InputErrorOf([&] { FitWhitening({far}, o); }).find("positive pairs"), std::string::npos);
  o.dims = 5;
  EXPECT_NE(InputErrorOf([&] { FitWhitening({good}, o); }).find("dims <= the descriptor's length"), std::string::npos);
  o.dims = 4;
  o.shrinkage = 0;
  EXPECT_NE(InputErrorOf([&] { FitWhitening({good}, o); }).find("shrinkage"), std::string::npos);
}

using testing_util::TinyLearnedModel;  // tensor_mean, a 16-long global descriptor.

// A whitening of `dims` rows for the tiny model's 16-value descriptor, seeded.
void RandomWhitening(uint64_t seed, int dims, std::vector<float>* mean, std::vector<float>* projection) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0, 1);
  mean->resize(16);
  projection->resize(16 * static_cast<size_t>(dims));
  for (float& v : *mean) v = 0.1f * normal(rng);
  for (float& v : *projection) v = normal(rng);
}

TEST(WhitenedModel, RetrievalDescriptorIsTheDescriptorBesideItsWhitenedPartAndRoundTrips) {
  TempDir tmp;
  LearnedModel::Create(TinyLearnedModel(), 5)->Save(tmp.path() / "a" / "plain.yaml");
  std::unique_ptr<LearnedModel> plain = LearnedModel::Load(tmp.path() / "a" / "plain.yaml");
  std::vector<float> g(16);
  for (int k = 0; k < 16; ++k) g[k] = std::sin(1.0f + k);
  EXPECT_EQ(plain->RetrievalDescriptor(g, false), g);  // No whitening: the descriptor itself.
  EXPECT_EQ(plain->info().RetrievalDims(), 16);
  std::vector<float> mean, projection;
  RandomWhitening(7, 5, &mean, &projection);
  ModelProvenance fit;
  fit.command = "janus train whitening (test)";
  fit.training_worlds = {"scenes/train/fit_301.yaml"};
  plain->SetWhitening(mean, projection, 5, 0.75, fit);
  plain->SaveBesideWeights(tmp.path() / "b" / "whitened.yaml");  // Elsewhere: the weights are copied.
  EXPECT_TRUE(fs::exists(tmp.path() / "b" / "plain.pt"));
  EXPECT_TRUE(fs::exists(tmp.path() / "b" / "whitened.whitening.bin"));
  const std::unique_ptr<LearnedModel> m = LearnedModel::Load(tmp.path() / "b" / "whitened.yaml");
  EXPECT_EQ(m->info().RetrievalDims(), 21);
  EXPECT_EQ(m->info().whitening_training.command, fit.command);
  EXPECT_EQ(m->info().whitening_training.training_worlds, fit.training_worlds);
  EXPECT_EQ(m->whitening_mean(), mean);
  EXPECT_EQ(m->whitening_projection(), projection);
  // By hand: [sqrt(1 - a) g, sqrt(a) unit(P (g - m))].
  Eigen::VectorXd y(5);
  for (int r = 0; r < 5; ++r) {
    double v = 0;
    for (int k = 0; k < 16; ++k) v += projection[r * 16 + k] * (static_cast<double>(g[k]) - mean[k]);
    y(r) = v;
  }
  y.normalize();
  const std::vector<float> bright = m->RetrievalDescriptor(g, false), dark = m->RetrievalDescriptor(g, true);
  ASSERT_EQ(bright.size(), 21u);
  ASSERT_EQ(dark.size(), 21u);
  for (int k = 0; k < 16; ++k) {
    EXPECT_NEAR(bright[k], std::sqrt(0.25) * g[k], 1e-6) << k;
    EXPECT_EQ(dark[k], g[k]) << k;  // A dark image: the descriptor alone.
  }
  for (int r = 0; r < 5; ++r) {
    EXPECT_NEAR(bright[16 + r], std::sqrt(0.75) * y(r), 1e-6) << r;
    EXPECT_EQ(dark[16 + r], 0.f) << r;
  }
  // Saved beside its own weights, the weights are not copied again and the model is the same.
  m->SaveBesideWeights(tmp.path() / "b" / "again.yaml");
  EXPECT_EQ(ReadFile(tmp.path() / "b" / "again.whitening.bin"), ReadFile(tmp.path() / "b" / "whitened.whitening.bin"));
  EXPECT_EQ(LearnedModel::Load(tmp.path() / "b" / "again.yaml")->RetrievalDescriptor(g, false), bright);
  EXPECT_NE(InputErrorOf([&] { plain->SetWhitening(mean, projection, 4, 0.5, fit); }).find("projection"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] { plain->SetWhitening(mean, projection, 5, 1.0, fit); }).find("0 < weight < 1"),
            std::string::npos);
}

TEST(WhitenedModel, AHostileWhiteningFileIsAnInputErrorNamingIt) {
  TempDir tmp;
  LearnedModel::Create(TinyLearnedModel(), 5)->Save(tmp.path() / "plain.yaml");
  std::unique_ptr<LearnedModel> model = LearnedModel::Load(tmp.path() / "plain.yaml");
  std::vector<float> mean, projection;
  RandomWhitening(8, 4, &mean, &projection);
  model->SetWhitening(mean, projection, 4, 0.5, ModelProvenance{});
  const fs::path yaml = tmp.path() / "w.yaml", bin = tmp.path() / "w.whitening.bin";
  model->SaveBesideWeights(yaml);
  const std::string bytes = ReadFile(bin), yaml_text = ReadFile(yaml);
  auto load_error = [&] { return InputErrorOf([&] { LearnedModel::Load(yaml); }); };
  EXPECT_EQ(load_error(), "");
  WriteFileAtomic(bin, bytes.substr(0, bytes.size() - 7));  // Truncated.
  EXPECT_NE(load_error().find(bin.string() + ": the whitening of"), std::string::npos) << load_error();
  std::string flipped = bytes;
  flipped[9] ^= 1;  // Same size, other contents.
  WriteFileAtomic(bin, flipped);
  EXPECT_NE(load_error().find("global_whitening_id"), std::string::npos) << load_error();
  std::string nan = bytes;
  const float q = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + 12, &q, sizeof q);
  WriteFileAtomic(bin, nan);
  // The id names the bytes, so a NaN needs a YAML that names them too: edit the id.
  std::string nan_yaml = yaml_text;
  const std::string old_id = LearnedWeightsId(bytes), new_id = LearnedWeightsId(nan);
  nan_yaml.replace(nan_yaml.find(old_id), old_id.size(), new_id);
  WriteFileAtomic(yaml, nan_yaml);
  EXPECT_NE(load_error().find("non-finite"), std::string::npos) << load_error();
  WriteFileAtomic(bin, bytes);
  std::string folder_yaml = yaml_text;
  folder_yaml.replace(folder_yaml.find("global_whitening: w.whitening.bin"), 33, "global_whitening: ../w.whitening.bin");
  WriteFileAtomic(yaml, folder_yaml);
  EXPECT_NE(load_error().find("global_whitening"), std::string::npos) << load_error();
  std::string dims_yaml = yaml_text;
  dims_yaml.replace(dims_yaml.find("global_whitening_dims: 4"), 24, "global_whitening_dims: 17");
  WriteFileAtomic(yaml, dims_yaml);
  EXPECT_NE(load_error().find("global_whitening_dims"), std::string::npos) << load_error();
  fs::remove(bin);
  WriteFileAtomic(yaml, yaml_text);
  EXPECT_NE(load_error().find(bin.string()), std::string::npos) << load_error();
}

// The command on the tiny scene: a fresh tiny model (the fit needs descriptors, not good
// ones), the summer traverse's rear camera against both traverses' front cameras.
TEST(TrainWhiteningCommand, WritesALoadableModelTheSameForOneAndTwoThreads) {
  TempDir tmp;
  testing_util::GenerateTinyDataset(tmp.path() / "tiny");
  LearnedModel::Create(TinyLearnedModel(), 5)->Save(tmp.path() / "m" / "tiny.yaml");
  auto run = [&](int threads, const std::string& out) {
    return RunJanus("train whitening " + (tmp.path() / "tiny").string() + " --model " +
                    (tmp.path() / "m" / "tiny.yaml").string() + " -o " + (tmp.path() / out).string() +
                    " --reference forward_summer/rear --query forward_summer/front --query backward_night/front"
                    " --dims 8 --radius 20 --world scenes/tiny.yaml --threads " + std::to_string(threads));
  };
  const auto one = run(1, "one/w.yaml"), two = run(2, "two/w.yaml");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_NE(one.out.find("from 2 sets"), std::string::npos) << one.out;
  // The validation before and after, on the tiny scene with its night traverse driven forward
  // (validation takes the rear reference against the front queries of the same direction).
  std::string world = ReadFile(testing_util::SourceDir() / "scenes/tiny.yaml");
  world.replace(world.find("direction: backward"), 19, "direction: forward");
  WriteFileAtomic(tmp.path() / "forward.yaml", world);
  const auto gen = RunJanus("-q generate " + (tmp.path() / "forward.yaml").string() + " -o " +
                            (tmp.path() / "forward").string());
  ASSERT_EQ(gen.exit_code, 0) << gen.err;
  TrainWhiteningOptions v;
  v.model = tmp.path() / "m" / "tiny.yaml";
  v.output = tmp.path() / "v" / "w.yaml";
  v.datasets = {tmp.path() / "tiny"};
  v.reference = "forward_summer/rear";
  v.fit.dims = 8;
  v.fit.radius_m = 20;
  v.weight = 0.5;
  v.validation = tmp.path() / "forward";
  v.threads = 2;
  const TrainWhiteningSummary vs = TrainWhitening(v);
  const int frames = Dataset::Open(v.validation).ReadTraverse("backward_night").num_frames;
  EXPECT_EQ(vs.before.queries, frames);
  EXPECT_EQ(vs.after.queries, frames);
  // The model before is the tiny model itself: its own validation, recomputed here.
  const ValidationPoint plain = ValidateGlobal(*LearnedModel::Load(v.model), v.validation, 1);
  EXPECT_EQ(vs.before.recall_at_30m, plain.recall_at_30m);
  EXPECT_EQ(vs.before.recall_at_60m, plain.recall_at_60m);
  // After: the model written, whitening included.
  const ValidationPoint whitened = ValidateGlobal(*LearnedModel::Load(v.output), v.validation, 1);
  EXPECT_EQ(vs.after.recall_at_30m, whitened.recall_at_30m);
  EXPECT_EQ(vs.after.recall_at_60m, whitened.recall_at_60m);
  EXPECT_EQ(vs.before.chance_at_60m, vs.after.chance_at_60m);  // Chance is the poses'.
  EXPECT_GT(vs.after.chance_at_60m, 0);
  EXPECT_NE(one.err.find("train whitening: descriptors"), std::string::npos) << one.err;  // Progress.
  EXPECT_EQ(ReadFile(tmp.path() / "one" / "w.whitening.bin"), ReadFile(tmp.path() / "two" / "w.whitening.bin"));
  const std::unique_ptr<LearnedModel> m = LearnedModel::Load(tmp.path() / "one" / "w.yaml");
  EXPECT_EQ(m->info().RetrievalDims(), 16 + 8);
  EXPECT_EQ(m->info().whitening_training.training_worlds, std::vector<std::string>{"scenes/tiny.yaml"});
  EXPECT_NE(m->info().whitening_training.command.find("janus train whitening"), std::string::npos);
  // Retrieval's descriptors of a traverse: unit length, the whitened part included.
  const Dataset ds = Dataset::Open(tmp.path() / "tiny");
  MatchTraverse mt;
  mt.name = "q";
  mt.traverse = "backward_night";
  mt.camera = "front";
  mt.dataset = &ds;
  std::vector<DenseTensor> tensors;
  for (int f = 0; f < ds.ReadTraverse("backward_night").num_frames; ++f)
    tensors.push_back(m->Extract(ds.ReadRgb("backward_night", "front", f)));
  for (const DenseTensor& t : tensors) mt.tensors.push_back(t.View());
  const GlobalDescriptors g = LearnedGlobalDescriptors(*m, mt, 2);
  ASSERT_EQ(g.rows.cols(), 24);
  for (long i = 0; i < g.rows.rows(); ++i) EXPECT_NEAR(g.rows.row(i).norm(), 1, 1e-5) << i;
  // Bad input: exit 2 and the option named.
  const auto bad = RunJanus("train whitening " + (tmp.path() / "tiny").string() + " --model " +
                            (tmp.path() / "m" / "tiny.yaml").string() + " -o " + (tmp.path() / "bad.yaml").string() +
                            " --reference forward_summer");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--reference 'forward_summer'"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(tmp.path() / "bad.yaml"));
}

}  // namespace
}  // namespace janus::experiments
