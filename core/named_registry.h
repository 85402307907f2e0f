// A thread-safe list of backends known by name, in registration order: the one registry
// logic behind the renderers (sim/render/renderer.h) and the feature extractors
// (matcher/feature_extractor.h).
#pragma once

#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

namespace janus {

// `Backend` is copyable and has a std::string member `name`.
template <typename Backend>
class NamedRegistry {
 public:
  // `what` names the kind of backend in messages ("renderer", "feature extractor").
  explicit NamedRegistry(std::string what) : what_(std::move(what)) {}

  // Adds `backend`. An empty or taken name is a bug (two backends would answer to one
  // name): an internal check aborts.
  void Add(Backend backend) {
    JANUS_CHECK_MSG(!backend.name.empty(), what_ << " backend without a name");
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Backend& b : backends_)
      JANUS_CHECK_MSG(b.name != backend.name, what_ << " backend '" << backend.name << "' registered twice");
    backends_.push_back(std::move(backend));
  }

  // A copy of backend `name`, so that it is used outside the lock; InputError naming the
  // known backends otherwise.
  Backend Find(const std::string& name) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string known;
    for (const Backend& b : backends_) {
      if (b.name == name) return b;
      known += (known.empty() ? "" : ", ") + b.name;
    }
    JANUS_INPUT_ERROR("unknown " << what_ << " '" << name << "' (known: " << known << ")");
  }

  // Names of the registered backends, in registration order.
  std::vector<std::string> Names() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> names;
    for (const Backend& b : backends_) names.push_back(b.name);
    return names;
  }

 private:
  const std::string what_;
  mutable std::mutex mutex_;
  std::vector<Backend> backends_;  // Registration order.
};

}  // namespace janus
