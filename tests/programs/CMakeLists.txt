# The real programs run as tests: exit codes, output and error messages.
add_executable(program_tests mojo_cli_test.cpp mojo_prepare_test.cpp)
target_include_directories(program_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(program_tests PRIVATE mojo_engine GTest::gtest GTest::gtest_main)
target_compile_definitions(program_tests PRIVATE
  MOJO_BINARY="$<TARGET_FILE:mojo>"
  MOJO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MOJO_SHARED_DIR="${MOJO_SHARED_DIR}")
add_dependencies(program_tests mojo)
if(MOJO_BUILD_MODEL)
  target_sources(program_tests PRIVATE mojo_train_test.cpp mojo_eval_test.cpp)
endif()
gtest_discover_tests(program_tests PROPERTIES LABELS program DISCOVERY_TIMEOUT 60)
