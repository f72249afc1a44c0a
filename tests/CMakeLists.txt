find_package(cmocka REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

foreach(name kinematics theta bezier collision trajectory cases solvers swept repair map)
  add_executable(test_${name} test_${name}.c)
  target_include_directories(test_${name} PRIVATE ${CMOCKA_INCLUDE_DIR})
  target_link_libraries(test_${name} PRIVATE selfmotion_json selfmotion_problems ${CMOCKA_LIBRARIES})
  target_compile_definitions(test_${name} PRIVATE SM_CASES_DIR="${SM_SHARED_DIR}/cases"
    SM_TEST_CASES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/cases")
  add_test(NAME ${name} COMMAND test_${name})
endforeach()

add_executable(test_lcm_glue test_lcm_glue.c)
target_include_directories(test_lcm_glue PRIVATE ${CMOCKA_INCLUDE_DIR})
target_link_libraries(test_lcm_glue PRIVATE selfmotion_json selfmotion_lcm ${CMOCKA_LIBRARIES})
target_compile_definitions(test_lcm_glue PRIVATE SM_CASES_DIR="${SM_SHARED_DIR}/cases"
  SM_TEST_CASES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/cases")
add_test(NAME lcm_glue COMMAND test_lcm_glue)

add_test(NAME cli
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py
          $<TARGET_FILE:selfmotion-plan> ${SM_SHARED_DIR}/cases)

# The daemon over real LCM, from a C client and from Python.
find_program(SM_LCM_LOGGER lcm-logger PATHS ${SM_LCM_PREFIX}/bin NO_DEFAULT_PATH REQUIRED)
add_executable(test_daemon test_daemon.c)
target_include_directories(test_daemon PRIVATE ${CMOCKA_INCLUDE_DIR})
target_link_libraries(test_daemon PRIVATE selfmotion_json selfmotion_lcmtypes ${CMOCKA_LIBRARIES})
target_compile_definitions(test_daemon PRIVATE
  SM_CASES_DIR="${SM_SHARED_DIR}/cases"
  SM_TEST_CASES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/cases"
  SM_DAEMON="$<TARGET_FILE:selfmotiond>"
  SM_PLAN="$<TARGET_FILE:selfmotion-plan>"
  SM_LCM_LOGGER="${SM_LCM_LOGGER}"
  SM_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(test_daemon selfmotiond selfmotion-plan)
add_test(NAME daemon COMMAND test_daemon)
add_test(NAME daemon_python
  COMMAND ${SM_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test_daemon.py
          $<TARGET_FILE:selfmotiond> $<TARGET_FILE:selfmotion-plan> ${SM_SHARED_DIR}/cases)
# The LCM contract: every request field away from its default, over the bus
# and through the log replay, equal to selfmotion-plan's JSON to the bit;
# every invalid value refused with the field named.
add_test(NAME lcm_contract
  COMMAND ${SM_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test_lcm_contract.py
          $<TARGET_FILE:selfmotiond> $<TARGET_FILE:selfmotion-plan> ${SM_SHARED_DIR}/cases)
set_tests_properties(daemon daemon_python lcm_contract PROPERTIES TIMEOUT 180)
# The same C daemon test with every daemon it starts under valgrind's
# memcheck: an invalid access or a definite or indirect leak is exit code
# 99, which the test's every stop checks.  Not in the sanitizer build
# (valgrind and ASan do not mix).
if(NOT SM_SANITIZE)
  find_program(SM_VALGRIND valgrind REQUIRED)
  add_test(NAME daemon_memcheck COMMAND test_daemon)
  set_tests_properties(daemon_memcheck PROPERTIES ENVIRONMENT SM_MEMCHECK=1 TIMEOUT 900)
endif()

# The Python tools: figures, and the client against a live daemon.
add_test(NAME plot
  COMMAND ${SM_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test_plot.py
          $<TARGET_FILE:selfmotion-plan> ${SM_SHARED_DIR}/cases)
add_test(NAME client
  COMMAND ${SM_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test_client.py
          $<TARGET_FILE:selfmotiond> $<TARGET_FILE:selfmotion-plan> ${SM_SHARED_DIR}/cases)
add_test(NAME spline
  COMMAND ${SM_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test_spline.py
          $<TARGET_FILE:selfmotion-plan> ${SM_SHARED_DIR}/cases)
set_tests_properties(plot client spline PROPERTIES TIMEOUT 180)

# The fuzz harnesses over their seed corpus (and whatever the fuzzers added
# to it), with any compiler: replay.c stands in for libFuzzer.  In the
# sanitizer build this replays under ASan and UBSan too.
foreach(name json lcm)
  add_executable(fuzz_${name}_replay fuzz/fuzz_${name}.c fuzz/replay.c)
  target_include_directories(fuzz_${name}_replay PRIVATE fuzz)
  target_link_libraries(fuzz_${name}_replay PRIVATE selfmotion_json selfmotion_lcm)
  add_test(NAME fuzz_corpus_${name}
    COMMAND fuzz_${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name})
endforeach()

# libFuzzer builds (clang; tools/fuzz.sh): -DSM_FUZZ=ON.
if(SM_FUZZ)
  foreach(name json lcm)
    add_executable(fuzz_${name} fuzz/fuzz_${name}.c)
    target_include_directories(fuzz_${name} PRIVATE fuzz)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${name} PRIVATE selfmotion_json selfmotion_lcm)
  endforeach()
endif()

# Soak (the full run: tools/soak.py DAEMON --requests 20000) and restart.
# Under ASan, freed memory waits in its quarantine: the resident size says
# nothing of the daemon's own, so that one check is left out there.
if(SM_SANITIZE)
  set(SM_SOAK_RSS --no-rss-check)
endif()
add_test(NAME soak COMMAND ${SM_VENV}/bin/python ${PROJECT_SOURCE_DIR}/tools/soak.py
                           $<TARGET_FILE:selfmotiond> --requests 2000 ${SM_SOAK_RSS})
add_test(NAME restart COMMAND ${SM_VENV}/bin/python ${PROJECT_SOURCE_DIR}/tools/soak.py
                              $<TARGET_FILE:selfmotiond> --restart --requests 200)
set_tests_properties(soak restart PROPERTIES TIMEOUT 300)

# What crosses the LCM boundary, to run again in other builds (tools/test.sh:
# GCC -O3 -flto, whose inlining of LCM's generated code differs from -O2's).
set_tests_properties(lcm_glue cli daemon daemon_python lcm_contract client fuzz_corpus_lcm
  PROPERTIES LABELS lcm)

# The Python tools take the bindings and selfmotion-plan of this build tree.
set_tests_properties(daemon_python lcm_contract plot client soak restart
  PROPERTIES ENVIRONMENT SELFMOTION_BUILD=${CMAKE_BINARY_DIR})
