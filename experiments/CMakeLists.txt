janus_add_library(NAME janus_experiments
  SRCS
    cache.cc
    oracle_bound.cc
    figures.cc
    paper.cc
    qualitative.cc
    results_db.cc
    runner.cc
    slurm.cc
    stages.cc
    sweep_spec.cc
    world_sweep.cc
  PUBLIC_LINK_LIBS
    janus_core
    janus_report
    janus_matcher
    janus_depth
    janus_analysis
    janus_covisibility
    janus_depth_quality
    janus_sim
    janus_sim_backends
    janus_baselines
    SQLite::SQLite3
)
# qualitative.cc renders the topo-metric figure offscreen with VTK.
target_link_libraries(janus_experiments PRIVATE VTK::CommonCore VTK::CommonDataModel
  VTK::RenderingCore VTK::RenderingOpenGL2)
# `janus train features`: the training loop over libtorch (docs/learning.md).
janus_add_library(NAME janus_train
  SRCS
    dense_loss.cc
    frame_loss.cc
    half_mean_loss.cc
    keypoint_loss.cc
    train_common.cc
    train_depth.cc
    train_features.cc
    train_whitening.cc
    train_vlad.cc
    train_gate.cc
  PUBLIC_LINK_LIBS
    janus_core
    janus_matcher
    janus_covisibility
    janus_depth
    janus_torch_model
    ${TORCH_LIBRARIES}
)
