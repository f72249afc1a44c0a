# The LCM types: C for the daemon, Java for lcm-spy, Python for clients;
# all generated at build time into build/lcmtypes/, never checked in.
file(GLOB SM_LCM_TYPES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(SM_LCMTYPES_DIR ${CMAKE_BINARY_DIR}/lcmtypes)
lcm_wrap_types(C_SOURCES sm_lcm_c_sources C_HEADERS sm_lcm_c_headers
  DESTINATION ${SM_LCMTYPES_DIR}/c ${SM_LCM_TYPES})
lcm_wrap_types(PYTHON_SOURCES sm_lcm_py_sources DESTINATION ${SM_LCMTYPES_DIR}/python ${SM_LCM_TYPES})
lcm_wrap_types(JAVA_SOURCES sm_lcm_java_sources DESTINATION ${SM_LCMTYPES_DIR}/java ${SM_LCM_TYPES})

add_library(selfmotion_lcmtypes STATIC ${sm_lcm_c_sources})
target_include_directories(selfmotion_lcmtypes SYSTEM PUBLIC ${SM_LCMTYPES_DIR}/c)
target_compile_options(selfmotion_lcmtypes PRIVATE -w)
# LCM's lcm_coretypes.h encodes and decodes a double through an int64_t
# pointer (and a float through an int32_t one): type punning that C's
# aliasing rules leave undefined.  With LTO, GCC inlined the generated
# decoder into the glue and read the doubles back as the zeros a memset had
# left (clearance, link radius, link lengths, duration lost over LCM).  So
# every translation unit that includes the generated headers is compiled
# with -fno-strict-aliasing: a PUBLIC option, which follows the headers to
# every target that links the types or the glue (the replay, the daemon,
# selfmotion-plan, the bench, the LCM tests, the fuzz harnesses).  It travels
# with the headers rather than keeping the types out of LTO because the
# punning sits in static inline functions that compile into whoever
# includes them (LCM's C++ types are headers only, all of them), and so the
# planning core, which never sees an LCM header, keeps strict aliasing and
# its LTO.  GCC and clang both keep the flag per function across LTO.
target_compile_options(selfmotion_lcmtypes PUBLIC -fno-strict-aliasing)
target_link_libraries(selfmotion_lcmtypes PUBLIC lcm)
add_custom_target(selfmotion_lcmtypes_python ALL DEPENDS ${sm_lcm_py_sources})
add_library(selfmotion::lcmtypes ALIAS selfmotion_lcmtypes)

find_package(Java 11 REQUIRED COMPONENTS Development)
include(UseJava)
add_jar(selfmotion_lcmtypes_jar SOURCES ${sm_lcm_java_sources} INCLUDE_JARS lcm-java
  OUTPUT_NAME selfmotion_lcmtypes OUTPUT_DIR ${SM_LCMTYPES_DIR})
