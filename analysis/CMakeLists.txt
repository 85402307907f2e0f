# Owned by the analysis layer; libraries are added here with janus_add_library.
add_subdirectory(report)
add_subdirectory(depth_quality)
janus_add_library(NAME janus_analysis SRCS chance.cc ground_truth.cc metrics.cc PUBLIC_LINK_LIBS janus_core)
janus_add_library(NAME janus_covisibility SRCS covisibility.cc correspondence.cc PUBLIC_LINK_LIBS janus_core janus_analysis)
