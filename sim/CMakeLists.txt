# Owned by the sim layer; libraries are added here with janus_add_library.
janus_add_library(NAME janus_sim
  SRCS
    condition.cc
    scene.cc
    traverse.cc
    world.cc
    world_buildings.cc
    world_context.cc
    world_furniture.cc
    world_movables.cc
    world_options.cc
    world_road.cc
    world_route.cc
    world_space.cc
    world_vegetation.cc
  PUBLIC_LINK_LIBS
    janus_core
)
target_compile_definitions(janus_sim PRIVATE JANUS_VERSION_STRING="${PROJECT_VERSION}")

# Renderer interface and registry, then the backends (sim/render/CMakeLists.txt).
add_subdirectory(render)
