#include "sim/render/backends.h"

#include <mutex>

#include "sim/render/blender/blender_renderer.h"
#include "sim/render/vtk/vtk_renderer.h"

namespace janus::sim {

void RegisterBuiltinRenderers() {
  static std::once_flag once;
  // Registration order is the order RendererBackends() lists them in.
  std::call_once(once, [] {
    RegisterVtkRenderer();
    RegisterBlenderRenderer();
  });
}

}  // namespace janus::sim
