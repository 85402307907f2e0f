janus_add_test(NAME dataset_test SRCS dataset_test.cc LINK_LIBS janus_core)
janus_add_test(NAME options_test SRCS options_test.cc LINK_LIBS janus_core)
janus_add_test(NAME geometry_test SRCS geometry_test.cc LINK_LIBS janus_core)
janus_add_test(NAME progress_test SRCS progress_test.cc LINK_LIBS janus_core)
