# selfmotiond's parts (the reply cache and its join rule, the queue, the
# outbox, the fleet's membership and hashing, the network checks), each
# with a unit test that needs neither the bus nor a fork
# (tests/test_daemon_parts.c); their headers are private to the daemon and
# its tests.
add_library(selfmotion_daemon STATIC cache.c queue.c outbox.c fleet.c netcheck.c)
target_include_directories(selfmotion_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_daemon PUBLIC selfmotion::lcm)
add_library(selfmotion::daemon ALIAS selfmotion_daemon)
