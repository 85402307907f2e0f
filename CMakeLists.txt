cmake_minimum_required(VERSION 3.22)
project(janus VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# ./janus test --sanitize: everything under AddressSanitizer and UBSan (build-sanitize/).
option(JANUS_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# ./janus fuzz: clang, libFuzzer instrumentation plus ASan and UBSan (build-fuzz/).
option(JANUS_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(JANUS_SANITIZE OR JANUS_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(JANUS_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(JanusHelpers)

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d dnn features2d)
find_package(OpenEXR REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(ZLIB REQUIRED)
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel FiltersSources FiltersCore FiltersGeneral
  RenderingCore RenderingOpenGL2 RenderingFreeType InteractionStyle IOImage)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
# libtorch (Debian's libtorch-dev, CPU): the learned feature backend and `janus train`.
find_package(Torch REQUIRED)

include_directories(${CMAKE_CURRENT_SOURCE_DIR})
enable_testing()

# The layers, lowest first (docs/architecture.md); tests/ mirrors them.
set(JANUS_LAYERS core sim matcher analysis importers experiments apps)
foreach(layer IN LISTS JANUS_LAYERS)
  add_subdirectory(${layer})
endforeach()
add_subdirectory(tests)
add_subdirectory(fuzz)
