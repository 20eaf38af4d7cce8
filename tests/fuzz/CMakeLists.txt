# Fuzz targets for the BVH, ASF/AMC and npz readers, prediction and dataset files, JSON (marker
# layouts, the typed field reader) and, with the model library, the training configs and model
# metadata. Every build links each with a replay driver
# and runs it over corpus/<target>/ as a test; MOJO_BUILD_FUZZERS=ON (clang) also builds the
# libFuzzer binaries: scripts/fuzz.sh runs them.
foreach(target bvh asf_amc npz prediction json)
  add_executable(${target}_fuzz_replay ${target}_fuzz.cpp replay_main.cpp)
  target_link_libraries(${target}_fuzz_replay PRIVATE mojo_engine)
  add_test(NAME fuzz_replay_${target}
           COMMAND ${target}_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS unit)
  if(MOJO_BUILD_FUZZERS)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
      message(FATAL_ERROR "MOJO_BUILD_FUZZERS needs clang (CXX=clang++-14)")
    endif()
    add_executable(${target}_fuzzer ${target}_fuzz.cpp)
    target_link_libraries(${target}_fuzzer PRIVATE mojo_engine)
    target_compile_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
    target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

# The model library's JSON (links LibTorch: replayed with the model build only).
if(MOJO_BUILD_MODEL)
  add_executable(config_fuzz_replay config_fuzz.cpp replay_main.cpp)
  target_link_libraries(config_fuzz_replay PRIVATE mojo_model)
  add_test(NAME fuzz_replay_config COMMAND config_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/config)
  set_tests_properties(fuzz_replay_config PROPERTIES LABELS unit)
  if(MOJO_BUILD_FUZZERS)
    add_executable(config_fuzzer config_fuzz.cpp)
    target_link_libraries(config_fuzzer PRIVATE mojo_model)
    target_compile_options(config_fuzzer PRIVATE -fsanitize=fuzzer)
    target_link_options(config_fuzzer PRIVATE -fsanitize=fuzzer)
  endif()
endif()
