# The real programs run as tests: exit codes, output and error messages.
add_executable(program_tests mojo_cli_test.cpp mojo_prepare_test.cpp)
target_include_directories(program_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(program_tests PRIVATE mojo_engine nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
target_compile_definitions(program_tests PRIVATE
  MOJO_BINARY="$<TARGET_FILE:mojo>"
  MOJO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MOJO_SHARED_DIR="${MOJO_SHARED_DIR}")
add_dependencies(program_tests mojo)
if(MOJO_BUILD_MODEL)
  target_sources(program_tests PRIVATE mojo_train_test.cpp mojo_eval_test.cpp blender_import_test.cpp
    mojo_export_test.cpp)
endif()
gtest_discover_tests(program_tests PROPERTIES LABELS program DISCOVERY_TIMEOUT 60)

# The Studio's programs (headless), the renderer's golden images and the glTF export checks.
if(TARGET mojo-studio)
  add_executable(studio_program_tests mojo_studio_test.cpp hostile_input_test.cpp mojo_take_test.cpp)
  target_include_directories(studio_program_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(studio_program_tests PRIVATE mojo_render nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(studio_program_tests PRIVATE
    MOJO_BINARY="$<TARGET_FILE:mojo>"
    MOJO_STUDIO_BINARY="$<TARGET_FILE:mojo-studio>"
    MOJO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MOJO_SHARED_DIR="${MOJO_SHARED_DIR}")
  add_dependencies(studio_program_tests mojo mojo-studio)
  gtest_discover_tests(studio_program_tests PROPERTIES LABELS program DISCOVERY_TIMEOUT 60)
  add_custom_target(update_golden_images
    COMMAND ${CMAKE_COMMAND} -E env MOJO_UPDATE_GOLDEN=1 $<TARGET_FILE:studio_program_tests>
            --gtest_filter=GoldenImages.*
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    DEPENDS studio_program_tests
    COMMENT "Rewriting tests/golden/*.png from the current renderer (look at them before committing)")
endif()
