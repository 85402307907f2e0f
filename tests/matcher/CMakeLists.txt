# Tests of the matcher layer (janus_add_test).
