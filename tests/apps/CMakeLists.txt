janus_add_test(NAME cli_test SRCS cli_test.cc LINK_LIBS janus_core)
add_dependencies(apps_cli_test janus)
janus_add_test(NAME real_data_test SRCS real_data_test.cc LINK_LIBS janus_core)
add_dependencies(apps_real_data_test janus)
