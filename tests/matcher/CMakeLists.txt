# Tests of the matcher layer (janus_add_test).
janus_add_test(NAME seq2single_test SRCS seq2single_test.cc LINK_LIBS janus_matcher)
janus_add_test(NAME keypoints_test SRCS keypoints_test.cc LINK_LIBS janus_matcher)
janus_add_test(NAME depth_noise_test SRCS depth_noise_test.cc LINK_LIBS janus_depth)
