#include "sim/render/renderer.h"

#include <utility>

#include "core/error.h"
#include "core/named_registry.h"

namespace janus::sim {
namespace {

NamedRegistry<RendererBackend>& TheRegistry() {
  static NamedRegistry<RendererBackend> registry("renderer");
  return registry;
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
  JANUS_CHECK_MSG(backend.create, "renderer backend '" << backend.name << "' without a create function");
  TheRegistry().Add(std::move(backend));
}

std::unique_ptr<Renderer> CreateRenderer(const std::string& name, const RenderOptions& options) {
  return TheRegistry().Find(name).create(options);
}

std::vector<std::string> RendererBackends() { return TheRegistry().Names(); }

std::string RendererUnavailableReason(const std::string& name) {
  const RendererBackend b = TheRegistry().Find(name);
  return b.unavailable_reason ? b.unavailable_reason() : "";
}

}  // namespace janus::sim
