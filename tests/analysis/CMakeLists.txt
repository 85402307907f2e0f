# Tests of the analysis layer (janus_add_test).
janus_add_test(NAME plot_test SRCS plot_test.cc LINK_LIBS janus_report)
