janus_add_library(NAME janus_core
  SRCS
    allocator.cc
    csv.cc
    dataset.cc
    error.cc
    format.cc
    geometry.cc
    io.cc
    logging.cc
    npz.cc
    options.cc
    progress.cc
    rng.cc
    safe_path.cc
  PUBLIC_LINK_LIBS
    Eigen3::Eigen
    ${OpenCV_LIBS}
    OpenEXR::OpenEXR
    yaml-cpp
    spdlog::spdlog
    Threads::Threads
    ZLIB::ZLIB
)
target_include_directories(janus_core PUBLIC ${OpenCV_INCLUDE_DIRS})

# core/version.h carries the git commit, refreshed at every build (rewritten only when it
# changes, so nothing recompiles unless the commit changes).
add_custom_target(janus_version
  COMMAND ${CMAKE_COMMAND} -DSRC_DIR=${PROJECT_SOURCE_DIR} -DPROJECT_VERSION=${PROJECT_VERSION}
          -DIN=${CMAKE_CURRENT_SOURCE_DIR}/version.h.in
          -DOUT=${PROJECT_BINARY_DIR}/generated/core/version.h
          -P ${PROJECT_SOURCE_DIR}/cmake/GitVersion.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/core/version.h)
add_dependencies(janus_core janus_version)
target_include_directories(janus_core PUBLIC ${PROJECT_BINARY_DIR}/generated)
