# Tests of the experiments layer (janus_add_test).
