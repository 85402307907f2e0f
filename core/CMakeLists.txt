janus_add_library(NAME janus_core
  SRCS
    dataset.cc
    error.cc
    geometry.cc
    io.cc
    logging.cc
    npz.cc
    options.cc
    progress.cc
    rng.cc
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
