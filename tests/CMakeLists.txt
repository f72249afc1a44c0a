find_package(cmocka REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

foreach(name kinematics theta bezier collision trajectory cases)
  add_executable(test_${name} test_${name}.c)
  target_include_directories(test_${name} PRIVATE ${CMOCKA_INCLUDE_DIR})
  target_link_libraries(test_${name} PRIVATE selfmotion_json ${CMOCKA_LIBRARIES})
  target_compile_definitions(test_${name} PRIVATE SM_CASES_DIR="${SM_SHARED_DIR}/cases")
  add_test(NAME ${name} COMMAND test_${name})
endforeach()

add_test(NAME cli
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py
          $<TARGET_FILE:selfmotion-plan> ${SM_SHARED_DIR}/cases)
