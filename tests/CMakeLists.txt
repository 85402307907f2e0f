# The shared gtest main: reseeds janus's RNG before every test.
add_library(janus_test_main STATIC test_main.cc test_util.cc)
target_link_libraries(janus_test_main PUBLIC janus_core GTest::gtest GTest::gmock)
target_include_directories(janus_test_main PUBLIC ${PROJECT_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(matcher)
add_subdirectory(analysis)
add_subdirectory(importers)
add_subdirectory(experiments)
add_subdirectory(apps)
