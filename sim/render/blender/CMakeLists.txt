# The Blender backend (Cycles as a child process; owned by the Blender renderer developer).
janus_add_library(NAME janus_sim_blender
  SRCS
    blender_renderer.cc
  PUBLIC_LINK_LIBS janus_sim_render janus_core
  PRIVATE_LINK_LIBS OpenEXR::OpenEXR)
# The script is found in the source tree at run time (JANUS_BLENDER_SCRIPT overrides).
target_compile_definitions(janus_sim_blender PRIVATE JANUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
