# MOJO Studio: predicting how 3D bodies move (MOJO, CVPR 2021) in C++.
# Libraries: mojo_engine (no GL, no LibTorch) <- mojo_model (LibTorch) <- app (GL, ImGui, CLI).
cmake_minimum_required(VERSION 3.18)
project(mojo_studio VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(MOJO_BUILD_MODEL "Build mojo_model (needs LibTorch: libtorch-dev)" ON)
option(MOJO_BUILD_APP "Build the programs in app/ (mojo CLI; GL parts need GLFW, OSMesa, ImGui)" ON)
option(MOJO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MOJO_BUILD_FUZZERS "Build libFuzzer targets (needs clang and libclang-rt-14-dev)" OFF)
set(MOJO_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/third_party)
include(mojo_compiler)
include(mojo_dependencies)

add_subdirectory(engine)
if(MOJO_BUILD_MODEL)
  add_subdirectory(model)
endif()
if(MOJO_BUILD_APP)
  add_subdirectory(app)
endif()
if(MOJO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(mojo_summary)
