# The offscreen VTK renderer (owned by the renderer developer).
janus_add_library(NAME janus_sim_vtk
  SRCS
    appearance.cc
    dataset_render.cc
    scene_mesh.cc
    textures.cc
    vtk_renderer.cc
  PUBLIC_LINK_LIBS janus_core
  PRIVATE_LINK_LIBS VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::RenderingOpenGL2)
if(TARGET janus_sim)
  target_link_libraries(janus_sim_vtk PUBLIC janus_sim)
endif()
