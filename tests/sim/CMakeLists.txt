# Tests of the sim layer (janus_add_test).
