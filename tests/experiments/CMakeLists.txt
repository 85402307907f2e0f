janus_add_test(NAME results_db_test SRCS results_db_test.cc LINK_LIBS janus_experiments)
janus_add_test(NAME sweep_test SRCS sweep_test.cc LINK_LIBS janus_experiments TIMEOUT 600)
add_dependencies(experiments_sweep_test janus)
