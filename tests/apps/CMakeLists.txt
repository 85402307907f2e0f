janus_add_test(NAME cli_test SRCS cli_test.cc LINK_LIBS janus_core)
add_dependencies(apps_cli_test janus)
janus_add_test(NAME cli_hostile_test SRCS cli_hostile_test.cc LINK_LIBS janus_core)
add_dependencies(apps_cli_hostile_test janus)
