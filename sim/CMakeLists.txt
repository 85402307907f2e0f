# Owned by the sim layer; libraries are added here with janus_add_library.
add_subdirectory(render/vtk)
