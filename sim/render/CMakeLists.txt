# The backend-neutral renderer layer: the Renderer interface and its registry, the
# appearance of a condition, rendering a dataset with any renderer (no VTK).
janus_add_library(NAME janus_sim_render
  SRCS
    appearance.cc
    dataset_render.cc
    renderer.cc
  PUBLIC_LINK_LIBS janus_sim janus_core)

# The backends, each in its own folder and library; they do not link each other.
add_subdirectory(vtk)
add_subdirectory(blender)

# RegisterBuiltinRenderers(): the one place that knows every backend.
janus_add_library(NAME janus_sim_backends
  SRCS
    backends.cc
  PUBLIC_LINK_LIBS janus_sim_render
  PRIVATE_LINK_LIBS janus_sim_vtk janus_sim_blender)
