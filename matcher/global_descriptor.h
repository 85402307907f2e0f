// Global image descriptors for top-N retrieval (Garg et al. 2019, section III: NetVLAD
// retrieval; janus uses VLAD over the dense tensor, or imported descriptors).
//
// VLAD (Jegou et al. 2010; Arandjelovic & Zisserman 2013 "All about VLAD"): every cell's
// C-vector (L2-normalised) is a local descriptor assigned to its nearest of K centres learnt
// by k-means on the reference traverse; residuals are summed per centre, each centre's block
// is L2-normalised (intra-normalisation), the K*C vector is L2-normalised, then optionally
// PCA-whitened to D dimensions and L2-normalised again.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/yaml_fields.h"
#include "matcher/dense_tensor.h"

namespace janus {

// Row-major matrix of descriptors, one row per frame.
using DescriptorMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct VladOptions {
  int num_clusters = 64;                 // K centres.
  int kmeans_iterations = 25;            // Lloyd iterations after k-means++ seeding.
  int max_training_locals = 50000;       // Local descriptors sampled (seeded) for k-means.
  unsigned long long seed = 7;           // Seed of sampling and k-means++.
  bool intra_normalization = true;       // L2 per centre block before the global L2.
  int pca_dims = 0;                      // PCA-whitening to this many dims; 0 = off.
  double whitening_epsilon = 1e-6;       // Added to eigenvalues before whitening.
  void Check() const;
  std::string ConfigString() const;
  // A sweep's `vlad` YAML map, read and written (whitening_epsilon is set in code only;
  // ConfigString() has every field).
  JANUS_YAML_FIELDS(num_clusters, kmeans_iterations, max_training_locals, seed, intra_normalization,
                    pca_dims)
};

// A trained VLAD model: codebook (K x C) and optional PCA-whitening.
class Vlad {
 public:
  Vlad() = default;
  // Learns the codebook from the cells of `tensors` (the reference traverse). Deterministic
  // for a seed, whatever the thread count. If pca_dims > 0 the whitening is learnt from the
  // VLAD vectors of `tensors` (pca_dims must be <= number of tensors).
  static Vlad Train(const std::vector<TensorView>& tensors, const VladOptions& options);
  // Builds from a given codebook (K x C, one centre per row), no whitening.
  static Vlad FromCodebook(const DescriptorMatrix& centres, const VladOptions& options);

  // The descriptor of one tensor (length K*C, or pca_dims when whitened).
  std::vector<float> Encode(const TensorView& tensor) const;
  int dims() const;
  const DescriptorMatrix& centres() const { return centres_; }

  void Save(const std::filesystem::path& path) const;   // NPZ: centres[, pca_mean, pca_proj]
  static Vlad Load(const std::filesystem::path& path, const VladOptions& options);

 private:
  VladOptions options_;
  DescriptorMatrix centres_;        // K x C.
  Eigen::VectorXf pca_mean_;        // K*C (empty when not whitened).
  DescriptorMatrix pca_proj_;       // pca_dims x K*C, rows scaled by 1/sqrt(eigenvalue + eps).
};

// Deterministic k-means with k-means++ seeding (Arthur & Vassilvitskii 2007) on the rows of
// `points`. Returns K x dims centres. Ties go to the lowest index.
DescriptorMatrix KMeans(const DescriptorMatrix& points, int k, int iterations,
                        unsigned long long seed);

// Global descriptors of a whole traverse (rows = frames), L2-normalised rows.
struct GlobalDescriptors {
  DescriptorMatrix rows;
  std::string source;  // What produced them (for messages).
};

// Computes VLAD descriptors of every tensor.
GlobalDescriptors EncodeAll(const Vlad& vlad, const std::vector<TensorView>& tensors);

// Imported descriptors from an NPZ whose arr_0 is N x D (seq2single imgGlobalDesc/<name>.npz);
// rows are L2-normalised on load. InputError on a bad file.
GlobalDescriptors LoadGlobalDescriptors(const std::filesystem::path& npz_path);
void SaveGlobalDescriptors(const std::filesystem::path& npz_path, const GlobalDescriptors& d);

}  // namespace janus
