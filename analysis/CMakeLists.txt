# Owned by the analysis layer; libraries are added here with janus_add_library.
add_subdirectory(report)
add_subdirectory(depth_quality)
