# The offscreen VTK renderer (owned by the renderer developer).
janus_add_library(NAME janus_sim_vtk
  SRCS
    scene_mesh.cc
    textures.cc
    vtk_renderer.cc
  PUBLIC_LINK_LIBS janus_sim_render janus_core
  PRIVATE_LINK_LIBS VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::RenderingOpenGL2)
