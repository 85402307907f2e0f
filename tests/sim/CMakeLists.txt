# Tests of the sim layer (janus_add_test).
janus_add_test(NAME render_vtk_test SRCS render_vtk_test.cc LINK_LIBS janus_sim_vtk)
janus_add_test(NAME scene_test SRCS scene_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME world_test SRCS world_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME traverse_test SRCS traverse_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME condition_test SRCS condition_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME world_options_test SRCS world_options_test.cc LINK_LIBS janus_sim)
janus_add_test(NAME render_conditions_test SRCS render_conditions_test.cc LINK_LIBS janus_sim_vtk janus_sim)
janus_add_test(NAME render_generate_test SRCS render_generate_test.cc LINK_LIBS janus_covisibility janus_sim)
