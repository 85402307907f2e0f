#include "sim/render/renderer.h"

#include <mutex>
#include <utility>

#include "core/error.h"

namespace janus::sim {
namespace {

struct Registry {
  std::mutex mutex;
  std::vector<RendererBackend> backends;  // Registration order.
};

Registry& TheRegistry() {
  static Registry registry;
  return registry;
}

// The backend `name` (a copy, so it is called outside the lock); InputError otherwise.
RendererBackend FindBackend(const std::string& name) {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::string known;
  for (const RendererBackend& b : r.backends) {
    if (b.name == name) return b;
    known += (known.empty() ? "" : ", ") + b.name;
  }
  JANUS_INPUT_ERROR("unknown renderer '" << name << "' (known: " << known << ")");
}

}  // namespace

void RenderOptions::Check() const {
  JANUS_CHECK_OPTION(RenderOptions, near_clip_m, near_clip_m > 0);
  JANUS_CHECK_OPTION(RenderOptions, far_clip_m, far_clip_m > near_clip_m);
  JANUS_CHECK_OPTION(RenderOptions, tile_size_m, tile_size_m > 0);
  JANUS_CHECK_OPTION(RenderOptions, detail_distance_m, detail_distance_m >= 0);
  JANUS_CHECK_OPTION(RenderOptions, max_lamp_lights, max_lamp_lights >= 0);
  JANUS_CHECK_OPTION(RenderOptions, segments, segments >= 3);
}

void RegisterRenderer(RendererBackend backend) {
  JANUS_CHECK_MSG(!backend.name.empty(), "renderer backend without a name");
  JANUS_CHECK_MSG(backend.create, "renderer backend '" << backend.name << "' without a create function");
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const RendererBackend& b : r.backends)
    JANUS_CHECK_MSG(b.name != backend.name, "renderer backend '" << backend.name << "' registered twice");
  r.backends.push_back(std::move(backend));
}

std::unique_ptr<Renderer> CreateRenderer(const std::string& name, const RenderOptions& options) {
  return FindBackend(name).create(options);
}

std::vector<std::string> RendererBackends() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const RendererBackend& b : r.backends) names.push_back(b.name);
  return names;
}

std::string RendererUnavailableReason(const std::string& name) {
  const RendererBackend b = FindBackend(name);
  return b.unavailable_reason ? b.unavailable_reason() : "";
}

}  // namespace janus::sim
