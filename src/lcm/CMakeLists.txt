# The LCM front end (include/selfmotion/lcm.h): the only code that encodes or
# decodes the types, the log replay and its check.
add_library(selfmotion_lcm STATIC lcm_shared.c lcm_planar.c lcm_arm.c lcm_glue.c reply_compare.c replay.c log_check.c)
target_link_libraries(selfmotion_lcm PUBLIC selfmotion::core selfmotion::lcmtypes PRIVATE Threads::Threads)
set_target_properties(selfmotion_lcm PROPERTIES EXPORT_NAME lcm)
add_library(selfmotion::lcm ALIAS selfmotion_lcm)
install(TARGETS selfmotion_lcm EXPORT selfmotionTargets)
