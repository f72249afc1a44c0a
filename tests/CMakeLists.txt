find_package(cmocka REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

foreach(name kinematics theta bezier collision trajectory cases solvers swept repair)
  add_executable(test_${name} test_${name}.c)
  target_include_directories(test_${name} PRIVATE ${CMOCKA_INCLUDE_DIR})
  target_link_libraries(test_${name} PRIVATE selfmotion_json selfmotion_problems ${CMOCKA_LIBRARIES})
  target_compile_definitions(test_${name} PRIVATE SM_CASES_DIR="${SM_SHARED_DIR}/cases"
    SM_TEST_CASES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/cases")
  add_test(NAME ${name} COMMAND test_${name})
endforeach()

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
set_tests_properties(daemon daemon_python PROPERTIES TIMEOUT 180)

# The Python tools: figures, and the client against a live daemon.
add_test(NAME plot
  COMMAND ${SM_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test_plot.py
          $<TARGET_FILE:selfmotion-plan> ${SM_SHARED_DIR}/cases)
add_test(NAME client
  COMMAND ${SM_VENV}/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/test_client.py
          $<TARGET_FILE:selfmotiond> $<TARGET_FILE:selfmotion-plan> ${SM_SHARED_DIR}/cases)
set_tests_properties(plot client PROPERTIES TIMEOUT 180)
