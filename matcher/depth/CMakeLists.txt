# Depth sources (gt, noisy, stereo, external): only core and OpenCV.
janus_add_library(NAME janus_depth
  SRCS
    depth_noise.cc
    depth_source.cc
    stereo_depth.cc
  PUBLIC_LINK_LIBS
    janus_core
)

# Keypoint depths of a MatchTraverse from a DepthSource (bridges janus_depth and the matcher).
janus_add_library(NAME janus_depth_keypoints
  SRCS
    keypoint_depth_source.cc
  PUBLIC_LINK_LIBS
    janus_depth
    janus_matcher
)
