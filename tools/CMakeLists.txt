# The benchmarks (BENCHMARKS.md).
add_executable(selfmotion-bench bench.c bench_daemon.c)
target_link_libraries(selfmotion-bench PRIVATE selfmotion::json selfmotion::lcm cjson Threads::Threads)
target_compile_definitions(selfmotion-bench PRIVATE SM_CASES_DIR="${SM_SHARED_DIR}/cases"
  SM_TEST_CASES_DIR="${PROJECT_SOURCE_DIR}/tests/cases")

add_executable(selfmotion-quality quality.c)
target_link_libraries(selfmotion-quality PRIVATE selfmotion::problems)
