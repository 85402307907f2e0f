# The shared gtest main: reseeds janus's RNG before every test.
add_library(janus_test_main STATIC test_main.cc test_util.cc)
target_link_libraries(janus_test_main PUBLIC janus_core GTest::gtest GTest::gmock)
target_include_directories(janus_test_main PUBLIC ${PROJECT_SOURCE_DIR})

foreach(layer IN LISTS JANUS_LAYERS)
  add_subdirectory(${layer})
endforeach()
