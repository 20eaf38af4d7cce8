# Fuzz targets for the BVH, ASF/AMC and npz readers. Every build links each with a replay driver
# and runs it over corpus/<target>/ as a test; MOJO_BUILD_FUZZERS=ON (clang) also builds the
# libFuzzer binaries: scripts/fuzz.sh runs them.
foreach(target bvh asf_amc npz)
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
