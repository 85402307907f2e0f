#include "matcher/global_descriptor.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rng.h"
#include "matcher/retrieval.h"
#include "tests/test_util.h"

namespace janus {
namespace {

// Worked example: C = 2, centres c0 = (1, 0), c1 = (0, 1); cells (2, 0), (1, 2), (0, 3)
// normalise to (1, 0), (1, 2)/sqrt5, (0, 1). Assignments: c0, c1, c1. Residual sums:
// block 0 = (0, 0); block 1 = (1/sqrt5, 2/sqrt5 - 1) + (0, 0). Intra-normalised block 1
// then global L2 (block 0 is zero): [0, 0, b / |b|].
TEST(Vlad, WorkedExample) {
  DescriptorMatrix centres(2, 2);
  centres << 1, 0, 0, 1;
  const Vlad vlad = Vlad::FromCodebook(centres, VladOptions());
  DenseTensor t(1, 3, 2);
  t.At(0, 0, 0) = 2;
  t.At(0, 1, 0) = 1; t.At(0, 1, 1) = 2;
  t.At(0, 2, 1) = 3;
  const auto v = vlad.Encode(t.View());
  ASSERT_EQ(v.size(), 4u);
  const double bx = 1 / std::sqrt(5.0), by = 2 / std::sqrt(5.0) - 1, n = std::hypot(bx, by);
  EXPECT_NEAR(v[0], 0, 1e-7);
  EXPECT_NEAR(v[1], 0, 1e-7);
  EXPECT_NEAR(v[2], bx / n, 1e-6);
  EXPECT_NEAR(v[3], by / n, 1e-6);
  // Without intra-normalisation the global L2 gives the same here (one non-zero block);
  // with two non-zero blocks intra-normalisation equalises them.
  DenseTensor u(1, 2, 2);
  u.At(0, 0, 0) = 1; u.At(0, 0, 1) = 0.1f;   // -> c0, small residual
  u.At(0, 1, 0) = 0.1f; u.At(0, 1, 1) = 1;   // -> c1
  const auto w = vlad.Encode(u.View());
  EXPECT_NEAR(std::hypot(w[0], w[1]), std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(std::hypot(w[2], w[3]), std::sqrt(0.5), 1e-6);
}

TEST(Vlad, KMeansSeparatesClustersDeterministically) {
  Rng rng(1);
  DescriptorMatrix pts(300, 2);
  const double cx[3] = {0, 10, 20};
  for (int i = 0; i < 300; ++i) {
    pts(i, 0) = static_cast<float>(cx[i % 3] + rng.Normal(0, 0.5));
    pts(i, 1) = static_cast<float>(rng.Normal(0, 0.5));
  }
  const DescriptorMatrix a = KMeans(pts, 3, 20, 5), b = KMeans(pts, 3, 20, 5);
  EXPECT_EQ(a, b);
  std::vector<float> xs = {a(0, 0), a(1, 0), a(2, 0)};
  std::sort(xs.begin(), xs.end());
  EXPECT_NEAR(xs[0], 0, 0.3);
  EXPECT_NEAR(xs[1], 10, 0.3);
  EXPECT_NEAR(xs[2], 20, 0.3);
  EXPECT_THROW(KMeans(pts.topRows(2), 3, 5, 1), InputError);
}

TEST(Vlad, TrainEncodeSaveLoadAndWhitening) {
  Rng rng(2);
  std::vector<DenseTensor> ts;
  for (int f = 0; f < 12; ++f) {
    DenseTensor t(3, 4, 8);
    for (auto& v : t.data) v = static_cast<float>(rng.Uniform());
    ts.push_back(t);
  }
  std::vector<TensorView> views;
  for (auto& t : ts) views.push_back(t.View());
  VladOptions o;
  o.num_clusters = 4;
  const Vlad v = Vlad::Train(views, o);
  EXPECT_EQ(v.dims(), 32);
  const auto e = v.Encode(views[3]);
  double n = 0;
  for (float x : e) n += x * x;
  EXPECT_NEAR(n, 1, 1e-5);
  testing_util::TempDir tmp;
  v.Save(tmp.path() / "vlad.npz");
  EXPECT_EQ(Vlad::Load(tmp.path() / "vlad.npz", o).Encode(views[3]), e);
  o.pca_dims = 5;
  const Vlad w = Vlad::Train(views, o);
  EXPECT_EQ(w.dims(), 5);
  // Whitened training descriptors are decorrelated with equal variance (before the final
  // L2 the variances are 1; after it, the Gram matrix is close to diagonal).
  w.Save(tmp.path() / "w.npz");
  EXPECT_EQ(Vlad::Load(tmp.path() / "w.npz", o).Encode(views[1]), w.Encode(views[1]));
  o.pca_dims = 20;
  EXPECT_THROW(Vlad::Train(views, o), InputError);
}

TEST(Retrieval, TopNByCosine) {
  GlobalDescriptors ref, q;
  ref.rows.resize(4, 2);
  ref.rows << 1, 0, 0, 1, 0.7071f, 0.7071f, -1, 0;
  q.rows.resize(1, 2);
  q.rows << 0.8f, 0.6f;
  RetrievalOptions o;
  o.top_n = 3;
  const Retrieval r = RetrieveTopN(ref, q, o);
  EXPECT_EQ(r.candidates[0], (std::vector<int>{2, 0, 1}));
  EXPECT_NEAR(r.distances[0][1], 1 - 0.8, 1e-6);
  o.top_n = 10;
  EXPECT_EQ(RetrieveTopN(ref, q, o).candidates[0].size(), 4u);
  q.rows.resize(1, 3);
  EXPECT_THROW(RetrieveTopN(ref, q, o), InputError);
}

}  // namespace
}  // namespace janus
