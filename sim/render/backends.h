// The built-in renderer backends: registers "vtk" (sim/render/vtk/) and "blender"
// (sim/render/blender/) with the registry of sim/render/renderer.h.
//
// Explicit rather than static-initialiser registration, which the linker drops from
// static libraries. Call it before CreateRenderer / RendererBackends /
// RendererUnavailableReason; the registry itself depends on no backend.
#pragma once

namespace janus::sim {

// Registers every built-in backend once; further calls do nothing (thread-safe).
void RegisterBuiltinRenderers();

}  // namespace janus::sim
