# Depth sources (gt, noisy, stereo, external, learned): core and OpenCV; the learned
# monocular depth runs libtorch (privately) and its optional gt alignment uses the Ceres fit
# of janus_depth_quality.
janus_add_library(NAME janus_depth
  SRCS
    depth_model.cc
    depth_noise.cc
    depth_source.cc
    stereo_depth.cc
  PUBLIC_LINK_LIBS
    janus_core
  PRIVATE_LINK_LIBS
    janus_depth_quality
    janus_torch_model
    ${TORCH_LIBRARIES}
)
# The learned source finds the committed models/ in the source tree.
target_compile_definitions(janus_depth PRIVATE JANUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Keypoint depths of a MatchTraverse from a DepthSource (bridges janus_depth and the matcher).
janus_add_library(NAME janus_depth_keypoints
  SRCS
    keypoint_depth_source.cc
  PUBLIC_LINK_LIBS
    janus_depth
    janus_matcher
)
# The fuzz build compiles libtorch's includers as C++17 (matcher/CMakeLists.txt says why).
if(JANUS_FUZZ)
  set_source_files_properties(depth_model.cc PROPERTIES COMPILE_OPTIONS -std=c++17)
endif()
