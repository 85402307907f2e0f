# Tests of the matcher layer (janus_add_test).
janus_add_test(NAME seq2single_test SRCS seq2single_test.cc LINK_LIBS janus_matcher)
janus_add_test(NAME keypoints_test SRCS keypoints_test.cc LINK_LIBS janus_matcher)
janus_add_test(NAME depth_noise_test SRCS depth_noise_test.cc LINK_LIBS janus_depth)
janus_add_test(NAME depth_source_test SRCS depth_source_test.cc LINK_LIBS janus_depth)
janus_add_test(NAME features_test SRCS features_test.cc LINK_LIBS janus_matcher)
janus_add_test(NAME vlad_test SRCS vlad_test.cc LINK_LIBS janus_matcher)
janus_add_test(NAME lostx_test SRCS lostx_test.cc LINK_LIBS janus_baselines)
janus_add_test(NAME depth_stereo_test SRCS depth_stereo_test.cc LINK_LIBS janus_depth)
