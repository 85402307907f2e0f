# Owned by the matcher layer; libraries are added here with janus_add_library.
add_subdirectory(depth)
