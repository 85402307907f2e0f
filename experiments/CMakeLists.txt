# Owned by the experiments layer; libraries are added here with janus_add_library.
