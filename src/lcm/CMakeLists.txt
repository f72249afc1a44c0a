# The LCM front end (include/selfmotion/lcm.h): the only code that encodes or
# decodes the types, and the log replay.
add_library(selfmotion_lcm STATIC lcm_glue.c replay.c)
target_link_libraries(selfmotion_lcm PUBLIC selfmotion::core selfmotion::lcmtypes PRIVATE Threads::Threads)
add_library(selfmotion::lcm ALIAS selfmotion_lcm)
