janus_add_test(NAME cli_test SRCS cli_test.cc LINK_LIBS janus_core)
add_dependencies(apps_cli_test janus)
