# Tests of the sim layer (janus_add_test).
janus_add_test(NAME render_vtk_test SRCS render_vtk_test.cc LINK_LIBS janus_sim_vtk)
