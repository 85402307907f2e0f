# Fuzz targets for every reader of outside data, built two ways:
#  - JANUS_FUZZ=ON (`./janus fuzz`, clang): libFuzzer binaries fuzz_<name> under ASan and
#    UBSan, run on a copy of the seed corpus fuzz/corpus/<name>/.
#  - otherwise: the same targets linked with standalone_main.cc, registered with ctest as
#    fuzz/<name>: every seed, then 2 s of seeded mutations (part of `./janus test`).
function(janus_add_fuzz_target)
  cmake_parse_arguments(F "" "NAME" "LINK_LIBS" ${ARGN})
  set(target fuzz_${F_NAME})
  if(JANUS_FUZZ)
    add_executable(${target} fuzz_${F_NAME}.cc fuzz_util.cc)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} fuzz_${F_NAME}.cc fuzz_util.cc standalone_main.cc)
    add_test(NAME fuzz/${F_NAME}
             COMMAND ${target} --seconds 2 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${F_NAME}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(fuzz/${F_NAME} PROPERTIES TIMEOUT 120)
  endif()
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${F_LINK_LIBS})
endfunction()

janus_add_fuzz_target(NAME npz LINK_LIBS janus_core)
janus_add_fuzz_target(NAME npy LINK_LIBS janus_core)
janus_add_fuzz_target(NAME image LINK_LIBS janus_core)
janus_add_fuzz_target(NAME dataset LINK_LIBS janus_core)
janus_add_fuzz_target(NAME yaml LINK_LIBS janus_core)
janus_add_fuzz_target(NAME gt_csv LINK_LIBS janus_analysis)
janus_add_fuzz_target(NAME world_yaml LINK_LIBS janus_sim)
janus_add_fuzz_target(NAME sweep_yaml LINK_LIBS janus_experiments)
janus_add_fuzz_target(NAME model LINK_LIBS janus_matcher)

# The binary seed corpora are written by this tool (not a test; rerun when writers change).
if(NOT JANUS_FUZZ)
  add_executable(fuzz_make_seeds make_seeds.cc)
  target_link_libraries(fuzz_make_seeds PRIVATE janus_core janus_matcher)
endif()
