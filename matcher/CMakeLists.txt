# Model files (YAML description + libtorch weights, size:hash and shape checks) shared by the
# learned features and the learned depth (matcher/depth/).
janus_add_library(NAME janus_torch_model
  SRCS
    torch_model_file.cc
  PUBLIC_LINK_LIBS
    janus_core
    ${TORCH_LIBRARIES}
)

# Owned by the matcher layer; libraries are added here with janus_add_library.
janus_add_library(NAME janus_matcher
  SRCS
    builtin_features.cc
    dense_tensor.cc
    dnn_features.cc
    feature_backends.cc
    feature_extractor.cc
    feature_store.cc
    global_descriptor.cc
    keypoints.cc
    learned_features.cc
    learned_model.cc
    npz_features.cc
    pipeline.cc
    place_matcher.cc
    retrieval.cc
    seq2single.cc
  PUBLIC_LINK_LIBS
    janus_core
  PRIVATE_LINK_LIBS
    janus_torch_model
    ${TORCH_LIBRARIES}
)
# The learned backend's sources find the janus source tree for the committed models/.
target_compile_definitions(janus_matcher PRIVATE JANUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Depth sources and baselines.
add_subdirectory(depth)
add_subdirectory(baselines)
# clang 14 with libstdc++ 12 cannot compile libtorch's headers as C++20 (std::vector of
# the incomplete c10::IValue): the fuzz build (clang, ./janus fuzz) compiles the sources that
# include libtorch's headers as C++17, which they need no more than (here and in depth/).
if(JANUS_FUZZ)
  set_source_files_properties(learned_features.cc learned_model.cc torch_model_file.cc
                              PROPERTIES COMPILE_OPTIONS -std=c++17)
endif()
