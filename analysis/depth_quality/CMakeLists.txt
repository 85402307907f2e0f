# Depth-quality metrics and the robust Ceres scale-and-shift alignment.
janus_add_library(NAME janus_depth_quality
  SRCS
    depth_quality.cc
  PUBLIC_LINK_LIBS
    janus_core
    Ceres::ceres
)
