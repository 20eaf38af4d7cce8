# GoogleTest suites mirroring the library trees. Labels: unit (fast, self-made data),
# shared (needs ../shared; skips with a message when absent), program (runs the real binaries).
include(GoogleTest)
set(MOJO_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The read-only shared/ folder (docs, mocap data)")
find_program(MOJO_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

function(mojo_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main mojo_warnings)
  target_compile_definitions(${name} PRIVATE
    MOJO_SHARED_DIR="${MOJO_SHARED_DIR}"
    MOJO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MOJO_PYTHON3="${MOJO_PYTHON3}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${T_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB ENGINE_UNIT_TESTS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/engine/io/*_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/engine/motion/*_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/engine/body/*_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/engine/fit/*_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/engine/util/*_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/engine/metrics/*_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/engine/export/*_test.cpp)
mojo_test(engine_unit_tests LABEL unit SOURCES ${ENGINE_UNIT_TESTS} LIBS mojo_engine Ceres::ceres
  TinyGLTF::TinyGLTF)

file(GLOB ENGINE_SHARED_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/shared_data/*_test.cpp)
mojo_test(engine_shared_data_tests LABEL shared SOURCES ${ENGINE_SHARED_TESTS} LIBS mojo_engine)

# Fuzz targets double as regression tests: a standalone driver replays the committed corpus.
add_subdirectory(fuzz)

# The command line of the `mojo` programs (app/cli/command_line.cpp), without the programs.
file(GLOB APP_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/cli/*_test.cpp)
mojo_test(app_cli_tests LABEL unit SOURCES ${APP_CLI_TESTS} ${PROJECT_SOURCE_DIR}/app/cli/command_line.cpp
  LIBS mojo_engine)

if(MOJO_BUILD_MODEL)
  file(GLOB MODEL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/model/*_test.cpp)
  mojo_test(model_unit_tests LABEL unit SOURCES ${MODEL_TESTS} LIBS mojo_model)
  target_compile_options(model_unit_tests PRIVATE -Wno-pedantic)
endif()

if(MOJO_BUILD_APP)
  add_subdirectory(programs)
endif()

if(MOJO_HAVE_GL)
  file(GLOB APP_RENDER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/render/*_test.cpp)
  mojo_test(app_render_tests LABEL unit SOURCES ${APP_RENDER_TESTS} LIBS mojo_render)
endif()
if(TARGET mojo_studio_core)
  file(GLOB APP_STUDIO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/studio/*_test.cpp)
  mojo_test(app_studio_tests LABEL unit SOURCES ${APP_STUDIO_TESTS} LIBS mojo_studio_core)
  target_compile_definitions(app_studio_tests PRIVATE MOJO_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
endif()
