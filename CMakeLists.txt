cmake_minimum_required(VERSION 3.25)
project(selfmotion VERSION 0.1.0 DESCRIPTION "Self-motion path planning for a planar 3R arm" LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# Programs land at the top of the build tree: build/selfmotion-plan.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(SM_WERROR "Treat warnings as errors (CI)" OFF)
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes -Wmissing-prototypes)
if(SM_WERROR)
  add_compile_options(-Werror)
endif()
# -std=c11 hides clock_gettime and friends.
add_compile_definitions(_POSIX_C_SOURCE=200809L)

# Whole-program optimisation lets the per-sample loop inline across files.
include(CheckIPOSupported)
check_ipo_supported(RESULT SM_IPO)
if(SM_IPO)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()

set(SM_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared specification and cases")
if(NOT EXISTS "${SM_SHARED_DIR}/cases")
  message(FATAL_ERROR "SM_SHARED_DIR=${SM_SHARED_DIR} has no cases/: the tests and the benchmark need it")
endif()

find_package(ccd REQUIRED)
find_package(cJSON REQUIRED)

# The planning core: no JSON, no LCM.
add_library(selfmotion STATIC
  src/bezier.c src/theta.c src/kinematics.c src/collision.c src/rng.c src/ga.c
  src/trajectory.c src/request.c src/planner.c)
target_include_directories(selfmotion PUBLIC src)
target_link_libraries(selfmotion PRIVATE ccd PUBLIC m)

# The JSON front end, shared by the CLI and the tests.
add_library(selfmotion_json STATIC src/json.c)
target_link_libraries(selfmotion_json PUBLIC selfmotion PRIVATE cjson)

add_executable(selfmotion-plan src/plan_main.c)
target_link_libraries(selfmotion-plan PRIVATE selfmotion_json)

add_executable(selfmotion-bench tools/bench.c)
target_link_libraries(selfmotion-bench PRIVATE selfmotion_json)
target_compile_definitions(selfmotion-bench PRIVATE SM_CASES_DIR="${SM_SHARED_DIR}/cases")

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
