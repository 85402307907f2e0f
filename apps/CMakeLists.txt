

add_executable(janus
  janus_main.cc
  command_line.cc
  cmd_generate.cc
  cmd_render.cc
  cmd_extract.cc
  cmd_match.cc
  cmd_evaluate.cc
  cmd_evaluate_depth.cc
  cmd_sweep.cc
  cmd_report.cc
  cmd_paper.cc
  cmd_import.cc
  cmd_export.cc
  cmd_bench.cc
  cmd_train.cc
  cmd_oracle.cc
  bench_render.cc
  bench_match.cc
  bench_sweep.cc
  bench_depth.cc
  bench_features.cc
)
target_compile_definitions(janus PRIVATE JANUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(janus PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(janus PRIVATE janus_core CLI11::CLI11)
# Every layer library that exists is linked (they are added as the layers are built).
foreach(lib janus_sim janus_sim_render janus_sim_backends janus_sim_vtk janus_sim_blender
        janus_matcher janus_analysis janus_experiments janus_depth janus_depth_quality janus_baselines janus_covisibility janus_train janus_importers)
  if(TARGET ${lib})
    target_link_libraries(janus PRIVATE ${lib})
  endif()
endforeach()
