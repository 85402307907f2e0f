# Tests of the sim layer (janus_add_test).
janus_add_test(NAME render_vtk_test SRCS render_vtk_test.cc LINK_LIBS janus_sim_backends janus_sim_vtk OPENGL_LEAKS)
# The renderer registry (sim/render/renderer.h) with a test backend; draws nothing.
janus_add_test(NAME render_registry_test SRCS render_registry_test.cc LINK_LIBS janus_sim_backends)
janus_add_test(NAME scene_test SRCS scene_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME world_test SRCS world_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME traverse_test SRCS traverse_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME condition_test SRCS condition_test.cc LINK_LIBS janus_sim)
# One appearance model: every condition parameter reaches the Appearance, the Blender job and script.
janus_add_test(NAME appearance_test SRCS appearance_test.cc LINK_LIBS janus_sim_render janus_sim_blender janus_sim)
janus_add_test(NAME world_options_test SRCS world_options_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME render_conditions_test SRCS render_conditions_test.cc LINK_LIBS janus_sim_backends janus_sim OPENGL_LEAKS)
janus_add_test(NAME render_generate_test SRCS render_generate_test.cc LINK_LIBS janus_covisibility janus_sim OPENGL_LEAKS)
janus_add_test(NAME blender_render_test SRCS blender_render_test.cc LINK_LIBS janus_sim_backends janus_sim_blender janus_sim TIMEOUT 240 OPENGL_LEAKS)
janus_add_test(NAME world_options_hostile_test SRCS world_options_hostile_test.cc LINK_LIBS janus_sim)
# The parts of the world builder (sim/world_*.h), on tiny worlds.
janus_add_test(NAME world_route_test SRCS world_route_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME world_space_test SRCS world_space_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME world_road_test SRCS world_road_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME world_buildings_test SRCS world_buildings_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME world_vegetation_test SRCS world_vegetation_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME world_furniture_test SRCS world_furniture_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME world_movables_test SRCS world_movables_test.cc LINK_LIBS janus_sim)
