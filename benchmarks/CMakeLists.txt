# Benchmark programs (Google Benchmark). Not run by the tests; results go into RESULTS.md with
# the machine and the command.
find_package(benchmark QUIET)
if(benchmark_FOUND AND Ceres_FOUND)
  add_executable(body_eval_bench body_eval_bench.cpp)
  target_include_directories(body_eval_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(body_eval_bench PRIVATE mojo_engine Ceres::ceres benchmark::benchmark)
  add_executable(fit_bench fit_bench.cpp)
  target_include_directories(fit_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fit_bench PRIVATE mojo_engine benchmark::benchmark)
else()
  message(STATUS "benchmarks: Google Benchmark (libbenchmark-dev) or Ceres missing, skipped")
endif()
