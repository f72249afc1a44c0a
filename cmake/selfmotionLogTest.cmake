# selfmotion_add_log_test(NAME LOG [TOLERANCE REL] [CHANNEL_PREFIX P])
#
# A CTest test NAME that replays the LCM log LOG (recorded with lcm-logger
# against selfmotiond; relative to the current source folder) through
# selfmotion-plan --lcm-log-check: it fails when any replayed reply differs
# from the reply recorded for the same request_id, in any field but utime
# and solve_seconds: bit for bit, or within the relative tolerance REL.
# CHANNEL_PREFIX: the daemon's --channel-prefix when the log was recorded.
function(selfmotion_add_log_test name log)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "TOLERANCE;CHANNEL_PREFIX" "")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "selfmotion_add_log_test(${name}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  get_filename_component(log "${log}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  set(command $<TARGET_FILE:selfmotion::selfmotion-plan> --lcm-log-in "${log}" --lcm-log-check)
  if(DEFINED arg_TOLERANCE)
    list(APPEND command --tolerance "${arg_TOLERANCE}")
  endif()
  if(DEFINED arg_CHANNEL_PREFIX)
    list(APPEND command --channel-prefix "${arg_CHANNEL_PREFIX}")
  endif()
  add_test(NAME "${name}" COMMAND ${command})
  set_tests_properties("${name}" PROPERTIES LABELS selfmotion-log)
endfunction()
