# The planning core: no JSON, no LCM.  Its public header is
# include/selfmotion/selfmotion.h.  Its private headers are one per owning
# module (arm.h, map.h, planar/planar.h, ...); sm_internal.h gathers them
# for the tests and tools that probe the core's building blocks, which
# selfmotion::internal hands them to, and to nothing else.
add_library(selfmotion STATIC
  deadline.c bezier.c path.c theta.c timing.c rng.c ga.c arm.c map.c exact.c refine.c repair.c repair_search.c request.c
  planner.c
  solve.c
  # the planar 3R arm
  planar/kinematics.c planar/collision.c planar/trajectory.c planar/swept.c planar/planar_problem.c
  planar/reorient.c planar/planar_repair.c planar/planar_request.c
  # the seven-joint SRS arm
  srs/srs.c srs/rotation.c srs/collision3.c srs/srs_problem.c srs/srs_obstacles.c srs/srs_evaluate.c srs/srs_balls.c srs/srs_duration.c srs/srs_request.c srs/srs_repair.c)
target_include_directories(selfmotion PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion PRIVATE ccd NLopt::nlopt PUBLIC m)
set_target_properties(selfmotion PROPERTIES EXPORT_NAME core)
add_library(selfmotion::core ALIAS selfmotion)
install(TARGETS selfmotion EXPORT selfmotionTargets)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/selfmotion TYPE INCLUDE)

add_library(selfmotion_internal INTERFACE)
target_include_directories(selfmotion_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_internal INTERFACE selfmotion::core)
add_library(selfmotion::internal ALIAS selfmotion_internal)
