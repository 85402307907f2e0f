# Tests of the analysis layer (janus_add_test).
