// The on-disk feature store: one traverse/camera's tensors, extracted once and reused.
//
// Layout of one entry (a folder):
//   header.yaml      rows, cols, channels, stride, num_frames, extractor config, dataset key
//   tensors.f32      num_frames x rows x cols x channels float32, little-endian, channel fastest
// The folder is <store>/<dataset key>/<traverse>/<camera>/<extractor name>-<config hash>/,
// so a different dataset, traverse, camera or extractor configuration never collides.
// tensors.f32 is memory-mapped read-only: a store larger than RAM works (pages are read on
// demand and dropped by the kernel).
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "core/yaml_fields.h"
#include "matcher/dense_tensor.h"

namespace janus {

class Dataset;
class FeatureExtractor;

struct FeatureStoreHeader {
  int rows = 0, cols = 0, channels = 0, stride = 16;  // Every tensor's shape; stride: pixels per cell.
  int num_frames = 0;
  // Keypoint channels, the first ones (TensorView::keypoint_channels; optional in header.yaml,
  // written only when a model extends its cells, absent: 0 = all channels).
  int keypoint_channels = 0;
  std::string extractor;    // Extractor name.
  std::string config;       // Extractor ConfigString().
  std::string source;       // What the tensors were computed from (dataset/traverse/camera).
  // header.yaml's required numbers, read and written in this order (then the three optional
  // strings, config and source written quoted).
  JANUS_YAML_FIELDS(rows, cols, channels, stride, num_frames)
};

// A read-only memory-mapped store entry.
class FeatureStore {
 public:
  // Maps <folder>/tensors.f32 after validating header.yaml and the file size.
  static std::unique_ptr<FeatureStore> Open(const std::filesystem::path& folder);
  ~FeatureStore();
  FeatureStore(const FeatureStore&) = delete;
  FeatureStore& operator=(const FeatureStore&) = delete;

  const FeatureStoreHeader& header() const { return header_; }
  const std::filesystem::path& folder() const { return folder_; }
  int num_frames() const { return header_.num_frames; }
  // Frame f's tensor (pointing into the mapping).
  TensorView Frame(int f) const;

 private:
  FeatureStore() = default;
  std::filesystem::path folder_;
  FeatureStoreHeader header_;
  const float* data_ = nullptr;
  size_t bytes_ = 0;
};

// Writes a store entry atomically (tensors.f32 streamed frame by frame, then header.yaml):
// `frame(f)` produces frame f's tensor; all frames must have the same shape (InputError
// naming the frame otherwise). Progress is reported on stderr.
void WriteFeatureStore(const std::filesystem::path& folder, FeatureStoreHeader header,
                       const std::function<DenseTensor(int frame)>& frame);

// The folder of the store entry for (dataset, traverse, camera, extractor).
std::filesystem::path FeatureStoreFolder(const std::filesystem::path& store_root,
                                         const Dataset& dataset, const std::string& traverse,
                                         const std::string& camera,
                                         const FeatureExtractor& extractor);

// Extracts (traverse, camera) of `dataset` into the store unless the entry exists (then it
// is reused; `overwrite` forces re-extraction). Returns the entry folder.
std::filesystem::path ExtractTraverse(const Dataset& dataset, const std::string& traverse,
                                      const std::string& camera,
                                      const FeatureExtractor& extractor,
                                      const std::filesystem::path& store_root,
                                      bool overwrite = false);

// Default store root of a dataset: <dataset>/cache/features.
std::filesystem::path DefaultFeatureStoreRoot(const Dataset& dataset);

}  // namespace janus
