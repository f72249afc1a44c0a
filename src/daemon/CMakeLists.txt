# selfmotiond's parts, each with a unit test that needs neither LCM nor a
# fork (tests/test_daemon_parts.c); their headers are private to the daemon.
add_library(selfmotion_daemon STATIC outbox.c)
target_include_directories(selfmotion_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_daemon PUBLIC selfmotion_lcm)
add_library(selfmotion::daemon ALIAS selfmotion_daemon)
