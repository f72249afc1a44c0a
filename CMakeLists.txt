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

# The layers, bottom up; each folder owns its targets, and each target
# has a selfmotion:: alias, the name its users link.
add_subdirectory(src/core)     # selfmotion::core: the planner, no JSON, no LCM
add_subdirectory(src/json)     # selfmotion::json: JSON requests and results
add_subdirectory(lcmtypes)     # selfmotion::lcmtypes: the generated C, Java and Python types
add_subdirectory(src/lcm)      # selfmotion::lcm: encode, decode, answer, replay
add_subdirectory(src/daemon)   # selfmotion::daemon: the daemon's cache, queue and outbox
add_subdirectory(src/programs) # selfmotiond, selfmotion-plan
add_subdirectory(tests/support) # random problems, for the tests and the quality benchmark
add_subdirectory(tools)        # selfmotion-bench, selfmotion-quality

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
