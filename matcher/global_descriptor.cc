#include "matcher/global_descriptor.h"

#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "core/error.h"
#include "core/npz.h"
#include "core/rng.h"
#include "matcher/parallel.h"

namespace janus {

void VladOptions::Check() const {
  JANUS_CHECK_OPTION(VladOptions, num_clusters, num_clusters >= 1);
  JANUS_CHECK_OPTION(VladOptions, kmeans_iterations, kmeans_iterations >= 0);
  JANUS_CHECK_OPTION(VladOptions, max_training_locals, max_training_locals >= 1);
  JANUS_CHECK_OPTION(VladOptions, pca_dims, pca_dims >= 0);
  JANUS_CHECK_OPTION(VladOptions, whitening_epsilon, whitening_epsilon >= 0);
}

std::string VladOptions::ConfigString() const {
  std::ostringstream s;
  s << "vlad;K=" << num_clusters << ";it=" << kmeans_iterations << ";n=" << max_training_locals
    << ";seed=" << seed << ";intra=" << intra_normalization << ";pca=" << pca_dims
    << ";eps=" << whitening_epsilon;
  return s.str();
}

namespace {

// Index of the nearest row of `centres` to `x` (squared Euclidean; ties -> lowest index).
int Nearest(const DescriptorMatrix& centres, const float* x, int dims, float* best_d2 = nullptr) {
  int best = 0;
  float bd = std::numeric_limits<float>::infinity();
  for (int c = 0; c < centres.rows(); ++c) {
    const float* m = centres.row(c).data();
    float d = 0;
    for (int i = 0; i < dims; ++i) {
      const float t = x[i] - m[i];
      d += t * t;
    }
    if (d < bd) {
      bd = d;
      best = c;
    }
  }
  if (best_d2) *best_d2 = bd;
  return best;
}

void NormalizeRow(float* v, int n) {
  double sq = 0;
  for (int i = 0; i < n; ++i) sq += static_cast<double>(v[i]) * v[i];
  if (sq <= 0) return;
  const float s = static_cast<float>(1.0 / std::sqrt(sq));
  for (int i = 0; i < n; ++i) v[i] *= s;
}

}  // namespace

DescriptorMatrix KMeans(const DescriptorMatrix& points, int k, int iterations, unsigned long long seed) {
  const int n = static_cast<int>(points.rows()), dims = static_cast<int>(points.cols());
  if (n == 0) JANUS_INPUT_ERROR("k-means: no points");
  if (k > n) JANUS_INPUT_ERROR("k-means: " << k << " clusters but only " << n << " points");
  Rng rng(DeriveSeed(seed, "kmeans++"));
  DescriptorMatrix centres(k, dims);
  centres.row(0) = points.row(rng.UniformInt(0, n - 1));
  std::vector<double> d2(n, std::numeric_limits<double>::infinity());
  for (int c = 1; c < k; ++c) {
    double total = 0;
    const float* last = centres.row(c - 1).data();
    for (int i = 0; i < n; ++i) {
      const float* x = points.row(i).data();
      double d = 0;
      for (int j = 0; j < dims; ++j) d += (double(x[j]) - last[j]) * (double(x[j]) - last[j]);
      d2[i] = std::min(d2[i], d);
      total += d2[i];
    }
    int pick = n - 1;
    if (total > 0) {
      double u = rng.Uniform() * total, acc = 0;
      for (int i = 0; i < n; ++i) {
        acc += d2[i];
        if (u < acc && d2[i] > 0) {
          pick = i;
          break;
        }
      }
    } else {
      pick = rng.UniformInt(0, n - 1);
    }
    centres.row(c) = points.row(pick);
  }
  std::vector<int> assign(n, -1);
  for (int it = 0; it < iterations; ++it) {
    std::vector<int> next(n);
    ParallelFor(n, 0, [&](long i) { next[i] = Nearest(centres, points.row(i).data(), dims); });
    if (next == assign) break;
    assign = next;
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(k, dims);
    std::vector<int> count(k, 0);
    for (int i = 0; i < n; ++i) {
      sums.row(assign[i]) += points.row(i).cast<double>();
      ++count[assign[i]];
    }
    for (int c = 0; c < k; ++c)
      if (count[c] > 0) centres.row(c) = (sums.row(c) / count[c]).cast<float>();
  }
  return centres;
}

namespace {

DescriptorMatrix NormalizedLocals(const TensorView& t) {
  DescriptorMatrix x(t.cells(), t.channels);
  for (int i = 0; i < t.cells(); ++i) {
    std::copy(t.Cell(i), t.Cell(i) + t.channels, x.row(i).data());
    NormalizeRow(x.row(i).data(), t.channels);
  }
  return x;
}

}  // namespace

Vlad Vlad::FromCodebook(const DescriptorMatrix& centres, const VladOptions& options) {
  options.Check();
  Vlad v;
  v.options_ = options;
  v.centres_ = centres;
  return v;
}

Vlad Vlad::Train(const std::vector<TensorView>& tensors, const VladOptions& options) {
  options.Check();
  if (tensors.empty()) JANUS_INPUT_ERROR("VLAD: no reference tensors to learn the codebook from");
  long total = 0;
  for (const auto& t : tensors) {
    CheckSameShape(tensors[0], t, "VLAD training tensor");
    total += t.cells();
  }
  const int C = tensors[0].channels;
  // Seeded sample of local descriptors without replacement (partial Fisher-Yates).
  std::vector<long> idx(total);
  std::iota(idx.begin(), idx.end(), 0L);
  const long m = std::min<long>(total, options.max_training_locals);
  Rng rng(DeriveSeed(options.seed, "vlad_sample"));
  for (long i = 0; i < m && total > m; ++i) {
    const long j = i + static_cast<long>(rng.Uniform() * (total - i));
    std::swap(idx[i], idx[std::min(j, total - 1)]);
  }
  idx.resize(m);
  std::sort(idx.begin(), idx.end());
  DescriptorMatrix pts(m, C);
  const int cells = tensors[0].cells();
  for (long i = 0; i < m; ++i) {
    const TensorView& t = tensors[idx[i] / cells];
    const float* v = t.Cell(static_cast<int>(idx[i] % cells));
    std::copy(v, v + C, pts.row(i).data());
    NormalizeRow(pts.row(i).data(), C);
  }
  const int k = std::min<long>(options.num_clusters, m);
  Vlad v = FromCodebook(KMeans(pts, k, options.kmeans_iterations, options.seed), options);
  if (options.pca_dims > 0) {
    const int n = static_cast<int>(tensors.size());
    if (options.pca_dims >= n)
      JANUS_INPUT_ERROR("VladOptions::pca_dims = " << options.pca_dims << " needs more than "
                                                   << options.pca_dims << " reference frames (have " << n << ")");
    const int D = k * C;
    Eigen::MatrixXd X(n, D);
    for (int i = 0; i < n; ++i) {
      const auto e = v.Encode(tensors[i]);
      for (int j = 0; j < D; ++j) X(i, j) = e[j];
    }
    const Eigen::VectorXd mean = X.colwise().mean();
    X.rowwise() -= mean.transpose();
    const Eigen::MatrixXd G = X * X.transpose() / n;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G);
    v.pca_mean_ = mean.cast<float>();
    v.pca_proj_.resize(options.pca_dims, D);
    for (int i = 0; i < options.pca_dims; ++i) {
      const int col = n - 1 - i;  // eigenvalues ascending
      const double lambda = std::max(es.eigenvalues()(col), 0.0);
      Eigen::VectorXd dir = X.transpose() * es.eigenvectors().col(col);
      const double nd = dir.norm();
      if (nd > 0) dir /= nd;
      // Deterministic sign: largest-magnitude component positive.
      Eigen::Index arg;
      dir.cwiseAbs().maxCoeff(&arg);
      if (dir(arg) < 0) dir = -dir;
      v.pca_proj_.row(i) = (dir / std::sqrt(lambda + options.whitening_epsilon)).cast<float>().transpose();
    }
  }
  return v;
}

int Vlad::dims() const {
  return pca_proj_.rows() > 0 ? static_cast<int>(pca_proj_.rows())
                              : static_cast<int>(centres_.rows() * centres_.cols());
}

std::vector<float> Vlad::Encode(const TensorView& t) const {
  const int K = static_cast<int>(centres_.rows()), C = static_cast<int>(centres_.cols());
  if (t.channels != C)
    JANUS_INPUT_ERROR("VLAD: tensor has C = " << t.channels << ", the codebook " << C);
  const DescriptorMatrix x = NormalizedLocals(t);
  std::vector<float> v(static_cast<size_t>(K) * C, 0.f);
  for (int i = 0; i < x.rows(); ++i) {
    const int c = Nearest(centres_, x.row(i).data(), C);
    float* block = v.data() + static_cast<size_t>(c) * C;
    for (int j = 0; j < C; ++j) block[j] += x(i, j) - centres_(c, j);
  }
  if (options_.intra_normalization)
    for (int c = 0; c < K; ++c) NormalizeRow(v.data() + static_cast<size_t>(c) * C, C);
  NormalizeRow(v.data(), K * C);
  if (pca_proj_.rows() == 0) return v;
  Eigen::Map<const Eigen::VectorXf> vv(v.data(), K * C);
  const Eigen::VectorXf w = pca_proj_ * (vv - pca_mean_);
  std::vector<float> out(w.data(), w.data() + w.size());
  NormalizeRow(out.data(), static_cast<int>(out.size()));
  return out;
}

void Vlad::Save(const std::filesystem::path& path) const {
  std::vector<std::pair<std::string, NpyArray>> arrays = {
      {"centres", NpyArray::FromFloat({centres_.rows(), centres_.cols()}, centres_.data())}};
  if (pca_proj_.rows() > 0) {
    arrays.push_back({"pca_mean", NpyArray::FromFloat({pca_mean_.size()}, pca_mean_.data())});
    arrays.push_back({"pca_proj", NpyArray::FromFloat({pca_proj_.rows(), pca_proj_.cols()}, pca_proj_.data())});
  }
  WriteNpz(path, arrays);
}

Vlad Vlad::Load(const std::filesystem::path& path, const VladOptions& options) {
  auto all = ReadNpz(path);
  if (!all.count("centres") || all.at("centres").shape.size() != 2)
    JANUS_INPUT_ERROR(path.string() << ": no 2-D array 'centres'");
  const NpyArray& c = all.at("centres");
  DescriptorMatrix centres(c.shape[0], c.shape[1]);
  const auto cv = c.ToFloat();
  std::copy(cv.begin(), cv.end(), centres.data());
  Vlad v = FromCodebook(centres, options);
  if (all.count("pca_proj")) {
    const NpyArray& p = all.at("pca_proj");
    const auto pv = p.ToFloat(), mv = all.at("pca_mean").ToFloat();
    v.pca_proj_.resize(p.shape[0], p.shape[1]);
    std::copy(pv.begin(), pv.end(), v.pca_proj_.data());
    v.pca_mean_ = Eigen::Map<const Eigen::VectorXf>(mv.data(), mv.size());
  }
  return v;
}

GlobalDescriptors EncodeAll(const Vlad& vlad, const std::vector<TensorView>& tensors) {
  GlobalDescriptors g;
  g.rows.resize(tensors.size(), vlad.dims());
  ParallelFor(static_cast<long>(tensors.size()), 0, [&](long i) {
    const auto e = vlad.Encode(tensors[i]);
    std::copy(e.begin(), e.end(), g.rows.row(i).data());
  });
  g.source = "VLAD";
  return g;
}

GlobalDescriptors LoadGlobalDescriptors(const std::filesystem::path& path) {
  const NpyArray a = ReadNpzArray(path, "arr_0");
  if (a.shape.size() != 2)
    JANUS_INPUT_ERROR(path.string() << ": arr_0 must be N x D global descriptors, has "
                                    << a.shape.size() << " dimensions");
  GlobalDescriptors g;
  g.source = path.string();
  g.rows.resize(a.shape[0], a.shape[1]);
  const auto v = a.ToFloat();
  std::copy(v.begin(), v.end(), g.rows.data());
  for (int i = 0; i < g.rows.rows(); ++i) {
    if (!g.rows.row(i).allFinite())
      JANUS_INPUT_ERROR(path.string() << ": row " << i << " holds a non-finite value");
    NormalizeRow(g.rows.row(i).data(), static_cast<int>(g.rows.cols()));
  }
  return g;
}

void SaveGlobalDescriptors(const std::filesystem::path& path, const GlobalDescriptors& d) {
  WriteNpz(path, {{"arr_0", NpyArray::FromFloat({d.rows.rows(), d.rows.cols()}, d.rows.data())}});
}

}  // namespace janus
