# janus_add_library(NAME n SRCS a.cc b.cc [PUBLIC_LINK_LIBS ...] [PRIVATE_LINK_LIBS ...])
# Explicit source lists only (no globbing).
function(janus_add_library)
  cmake_parse_arguments(JAL "" "NAME" "SRCS;PUBLIC_LINK_LIBS;PRIVATE_LINK_LIBS" ${ARGN})
  add_library(${JAL_NAME} STATIC ${JAL_SRCS})
  target_include_directories(${JAL_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${JAL_NAME} PUBLIC ${JAL_PUBLIC_LINK_LIBS} PRIVATE ${JAL_PRIVATE_LINK_LIBS})
  target_compile_options(${JAL_NAME} PRIVATE -Wall -Wextra -Wno-unused-parameter)
endfunction()

# janus_add_test(NAME seq2single_test SRCS ... LINK_LIBS ... [OPENGL_LEAKS])
# Registers the GoogleTest binary with ctest as <folder>/<name without _test>,
# e.g. tests/matcher/seq2single_test -> matcher/seq2single. Every test links the
# shared gtest main (tests/test_main.cc) that reseeds the RNG before each test.
# OPENGL_LEAKS: the test (or a janus process it runs) draws with VTK in an OpenGL context;
# Mesa's driver is unloaded at exit and leaves LeakSanitizer reports of 100-900 bytes whose
# stacks lie wholly in that unloaded module (measured 2026-12-15, docs/reliability.md), so
# under JANUS_SANITIZE leak detection is off for these tests; ASan and UBSan stay on.
function(janus_add_test)
  cmake_parse_arguments(JAT "OPENGL_LEAKS" "NAME;TIMEOUT" "SRCS;LINK_LIBS;LABELS" ${ARGN})
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  string(REGEX REPLACE "_test$" "" short ${JAT_NAME})
  set(target ${folder}_${JAT_NAME})
  add_executable(${target} ${JAT_SRCS})
  target_link_libraries(${target} PRIVATE ${JAT_LINK_LIBS} janus_test_main GTest::gtest GTest::gmock)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
  add_test(NAME ${folder}/${short} COMMAND ${target})
  if(NOT JAT_TIMEOUT)
    set(JAT_TIMEOUT 300)
  endif()
  set(env "JANUS_SOURCE_DIR=${PROJECT_SOURCE_DIR};JANUS_BINARY=${PROJECT_BINARY_DIR}/apps/janus")
  if(JAT_OPENGL_LEAKS AND JANUS_SANITIZE)
    list(APPEND env "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  set_tests_properties(${folder}/${short} PROPERTIES TIMEOUT ${JAT_TIMEOUT} ENVIRONMENT "${env}")
  if(JAT_LABELS)
    set_tests_properties(${folder}/${short} PROPERTIES LABELS "${JAT_LABELS}")
  endif()
endfunction()
