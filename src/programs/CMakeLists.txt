# The two programs: thin layers over the front ends.
add_executable(selfmotion-plan selfmotion_plan.c)
target_link_libraries(selfmotion-plan PRIVATE selfmotion::json selfmotion::lcm)

add_executable(selfmotiond selfmotiond.c)
target_link_libraries(selfmotiond PRIVATE selfmotion::daemon Threads::Threads)
# the LCM families' table (src/lcm/lcm_family.h), private to the LCM layer
target_include_directories(selfmotiond PRIVATE ${PROJECT_SOURCE_DIR}/src/lcm)

# Exported too, so that a downstream project can run them from CTest
# (selfmotion_add_log_test runs selfmotion::selfmotion-plan).
install(TARGETS selfmotion-plan selfmotiond EXPORT selfmotionTargets)
