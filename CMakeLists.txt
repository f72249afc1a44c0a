cmake_minimum_required(VERSION 3.25)
project(selfmotion VERSION 0.3.0 DESCRIPTION "Self-motion path planning for a planar 3R arm" LANGUAGES C)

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
# AddressSanitizer and UndefinedBehaviorSanitizer on everything built here
# (tools/test.sh --sanitize builds build-sanitize/ with it; CI runs both).
option(SM_SANITIZE "Build with ASan and UBSan; any report aborts" OFF)
option(SM_FUZZ "Also build the libFuzzer harnesses (clang; implies SM_SANITIZE)" OFF)
if(SM_FUZZ)
  set(SM_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
endif()
# -std=c11 hides clock_gettime and friends.
add_compile_definitions(_POSIX_C_SOURCE=200809L)

# Whole-program optimisation lets the per-sample loop inline across files.
include(CheckIPOSupported)
check_ipo_supported(RESULT SM_IPO)
if(SM_IPO AND NOT SM_SANITIZE)
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
endif()

set(SM_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared specification and cases")
if(NOT EXISTS "${SM_SHARED_DIR}/cases")
  message(FATAL_ERROR "SM_SHARED_DIR=${SM_SHARED_DIR} has no cases/: the tests and the benchmark need it")
endif()

find_package(ccd REQUIRED)
find_package(cJSON REQUIRED)
find_package(NLopt REQUIRED)
find_package(Threads REQUIRED)

# LCM >= 1.4 from PyPI's lcm wheel in the project's virtual environment
# (tools/setup.sh puts it there); its lcm-gen is the one that matches the
# library.  Its config names GLib2::glib for the static library, which we do
# not use: liblcm.so brings its own glib.
set(SM_VENV "${PROJECT_SOURCE_DIR}/.venv" CACHE PATH "The project's Python virtual environment")
file(GLOB SM_LCM_PREFIX LIST_DIRECTORIES true "${SM_VENV}/lib/python3*/site-packages")
list(APPEND CMAKE_PREFIX_PATH ${SM_LCM_PREFIX})
if(NOT TARGET GLib2::glib)
  add_library(GLib2::glib INTERFACE IMPORTED)
endif()
find_package(lcm 1.4 REQUIRED CONFIG)
include(${LCM_USE_FILE})
message(STATUS "LCM ${LCM_VERSION} from ${lcm_DIR}")
add_compile_definitions(SM_VERSION="${PROJECT_VERSION}")

# The planning core: no JSON, no LCM.
add_library(selfmotion STATIC
  src/bezier.c src/path.c src/theta.c src/timing.c src/kinematics.c src/collision.c src/rng.c src/ga.c
  src/trajectory.c src/swept.c src/map.c src/exact.c src/refine.c src/reorient.c src/repair.c src/request.c src/planner.c src/solve.c)
target_include_directories(selfmotion PUBLIC src)
target_link_libraries(selfmotion PRIVATE ccd NLopt::nlopt PUBLIC m)

# The JSON front end, shared by the CLI and the tests.
add_library(selfmotion_json STATIC src/json.c)
target_link_libraries(selfmotion_json PUBLIC selfmotion PRIVATE cjson)

# LCM types: C for the daemon, Java for lcm-spy, Python for clients; all
# generated at build time into build/lcmtypes/.
file(GLOB SM_LCM_TYPES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lcmtypes/*.lcm)
set(SM_LCMTYPES_DIR ${CMAKE_BINARY_DIR}/lcmtypes)
lcm_wrap_types(C_SOURCES sm_lcm_c_sources C_HEADERS sm_lcm_c_headers
  DESTINATION ${SM_LCMTYPES_DIR}/c ${SM_LCM_TYPES})
lcm_wrap_types(PYTHON_SOURCES sm_lcm_py_sources DESTINATION ${SM_LCMTYPES_DIR}/python ${SM_LCM_TYPES})
lcm_wrap_types(JAVA_SOURCES sm_lcm_java_sources DESTINATION ${SM_LCMTYPES_DIR}/java ${SM_LCM_TYPES})

add_library(selfmotion_lcmtypes STATIC ${sm_lcm_c_sources})
target_include_directories(selfmotion_lcmtypes SYSTEM PUBLIC ${SM_LCMTYPES_DIR}/c)
target_compile_options(selfmotion_lcmtypes PRIVATE -w)
# LCM's lcm_coretypes.h encodes and decodes a double through an int64_t
# pointer (and a float through an int32_t one): type punning that C's
# aliasing rules leave undefined.  With LTO, GCC inlined the generated
# decoder into the glue and read the doubles back as the zeros a memset had
# left (clearance, link radius, link lengths, duration lost over LCM).  So
# every translation unit that includes the generated headers is compiled
# with -fno-strict-aliasing: a PUBLIC option, which follows the headers to
# every target that links the types or the glue (the replay, the daemon,
# selfmotion-plan, the bench, the LCM tests, the fuzz harnesses).  It travels
# with the headers rather than keeping the types out of LTO because the
# punning sits in static inline functions that compile into whoever
# includes them (LCM's C++ types are headers only, all of them), and so the
# planning core, which never sees an LCM header, keeps strict aliasing and
# its LTO.  GCC and clang both keep the flag per function across LTO.
target_compile_options(selfmotion_lcmtypes PUBLIC -fno-strict-aliasing)
target_link_libraries(selfmotion_lcmtypes PUBLIC lcm)
add_custom_target(selfmotion_lcmtypes_python ALL DEPENDS ${sm_lcm_py_sources})

find_package(Java 11 REQUIRED COMPONENTS Development)
include(UseJava)
add_jar(selfmotion_lcmtypes_jar SOURCES ${sm_lcm_java_sources} INCLUDE_JARS lcm-java
  OUTPUT_NAME selfmotion_lcmtypes OUTPUT_DIR ${SM_LCMTYPES_DIR})

# The LCM glue: the only code that encodes or decodes the types.
add_library(selfmotion_lcm STATIC src/lcm_glue.c src/replay.c src/outbox.c)
target_link_libraries(selfmotion_lcm PUBLIC selfmotion selfmotion_lcmtypes)

add_executable(selfmotion-plan src/plan_main.c)
target_link_libraries(selfmotion-plan PRIVATE selfmotion_json selfmotion_lcm)

add_executable(selfmotiond src/daemon_main.c)
target_link_libraries(selfmotiond PRIVATE selfmotion_lcm Threads::Threads)

add_executable(selfmotion-bench tools/bench.c tools/bench_daemon.c)
target_link_libraries(selfmotion-bench PRIVATE selfmotion_json selfmotion_lcm cjson Threads::Threads)
target_compile_definitions(selfmotion-bench PRIVATE SM_CASES_DIR="${SM_SHARED_DIR}/cases"
  SM_TEST_CASES_DIR="${PROJECT_SOURCE_DIR}/tests/cases")

# Random problems, for the quality benchmark and the tests.
add_library(selfmotion_problems STATIC tools/random_problem.c)
target_include_directories(selfmotion_problems PUBLIC tools)
target_link_libraries(selfmotion_problems PUBLIC selfmotion)

add_executable(selfmotion-quality tools/quality.c)
target_link_libraries(selfmotion-quality PRIVATE selfmotion_problems)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
