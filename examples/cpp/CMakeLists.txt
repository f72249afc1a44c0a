# A downstream C++ project: everything it needs comes from
# find_package(selfmotion) (configure with -DCMAKE_PREFIX_PATH=<prefix>).
cmake_minimum_required(VERSION 3.16)
project(selfmotion_examples LANGUAGES C CXX)
find_package(selfmotion 0.5 REQUIRED)

# Over LCM, with the C++ types: ask a running selfmotiond for a plan.
add_executable(plan_over_lcm plan_over_lcm.cpp)
target_compile_features(plan_over_lcm PRIVATE cxx_std_17)
target_link_libraries(plan_over_lcm PRIVATE selfmotion::lcmtypes-cpp)

# In process, with the planner's library: the same plan without a daemon.
add_executable(plan_in_process plan_in_process.cpp)
target_compile_features(plan_in_process PRIVATE cxx_std_17)
target_link_libraries(plan_in_process PRIVATE selfmotion::json)

# A session recorded with lcm-logger against selfmotiond, replayed as a
# regression test: `ctest` fails when a reply would differ today.
enable_testing()
set(SELFMOTION_EXAMPLE_LOG "" CACHE FILEPATH "An LCM log of a session with selfmotiond")
if(SELFMOTION_EXAMPLE_LOG)
  selfmotion_add_log_test(recorded_session "${SELFMOTION_EXAMPLE_LOG}")
endif()
