# Tests of the analysis layer (janus_add_test).
janus_add_test(NAME plot_test SRCS plot_test.cc LINK_LIBS janus_report)
janus_add_test(NAME depth_quality_test SRCS depth_quality_test.cc LINK_LIBS janus_depth_quality)
janus_add_test(NAME covisibility_test SRCS covisibility_test.cc LINK_LIBS janus_covisibility janus_analysis)
janus_add_test(NAME metrics_test SRCS metrics_test.cc LINK_LIBS janus_analysis)
janus_add_test(NAME correspondence_test SRCS correspondence_test.cc LINK_LIBS janus_covisibility)
