# Tests of the matcher layer (janus_add_test).
janus_add_test(NAME depth_noise_test SRCS depth_noise_test.cc LINK_LIBS janus_depth)
