// The content-addressed stage cache of the sweep runner. A stage's output lives at
// <root>/<stage>/<hash of its key text>/, with key.txt holding the key: the same inputs
// and configuration give the same folder, so re-running or extending a sweep recomputes
// only what changed. Entries appear atomically (built in a temporary folder, renamed).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace janus::experiments {

// 16 hex digits of a 64-bit content hash of `text`.
std::string ContentHash(const std::string& text);

class StageCache {
 public:
  explicit StageCache(std::filesystem::path root) : root_(std::move(root)) {}
  const std::filesystem::path& root() const { return root_; }

  // The entry folder of (stage, key).
  std::filesystem::path Entry(const std::string& stage, const std::string& key) const;
  bool Has(const std::string& stage, const std::string& key) const;
  // Returns the entry folder, building it with `build(tmp_folder)` first if absent.
  // A concurrent or interrupted build never leaves a partial entry.
  std::filesystem::path GetOrBuild(const std::string& stage, const std::string& key,
                                   const std::function<void(const std::filesystem::path&)>& build);

 private:
  std::filesystem::path root_;
};

// A float32 array with its shape, stored raw with a small text header (little-endian).
void WriteFloatArray(const std::filesystem::path& path, const std::vector<size_t>& shape,
                     const std::vector<float>& data);
std::vector<float> ReadFloatArray(const std::filesystem::path& path, std::vector<size_t>* shape);
void WriteIntArray(const std::filesystem::path& path, const std::vector<size_t>& shape,
                   const std::vector<int>& data);
std::vector<int> ReadIntArray(const std::filesystem::path& path, std::vector<size_t>* shape);

}  // namespace janus::experiments
