# Depth sources (gt, noisy, stereo, external): only core and OpenCV.
janus_add_library(NAME janus_depth
  SRCS
    depth_noise.cc
    depth_source.cc
    stereo_depth.cc
  PUBLIC_LINK_LIBS
    janus_core
)
