# The LCM types: C for the daemon, C++ (headers only) for C++ stacks, Java
# for lcm-spy, Python for clients; all generated at build time into
# build/lcmtypes/, never checked in.
file(GLOB SM_LCM_TYPES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(SM_LCMTYPES_DIR ${CMAKE_BINARY_DIR}/lcmtypes)
# lcm-gen's C emitter writes into its output folder without creating it
# (the C++, Java and Python ones create theirs).  Ninja makes the folders of
# a rule's outputs first; Make does not, so under Unix Makefiles every type
# failed to emit.
file(MAKE_DIRECTORY ${SM_LCMTYPES_DIR}/c)
lcm_wrap_types(C_SOURCES sm_lcm_c_sources C_HEADERS sm_lcm_c_headers
  DESTINATION ${SM_LCMTYPES_DIR}/c ${SM_LCM_TYPES})
lcm_wrap_types(CPP_HEADERS sm_lcm_cpp_headers CPP11 DESTINATION ${SM_LCMTYPES_DIR}/cpp ${SM_LCM_TYPES})
lcm_wrap_types(PYTHON_SOURCES sm_lcm_py_sources DESTINATION ${SM_LCMTYPES_DIR}/python ${SM_LCM_TYPES})
lcm_wrap_types(JAVA_SOURCES sm_lcm_java_sources DESTINATION ${SM_LCMTYPES_DIR}/java ${SM_LCM_TYPES})

add_library(selfmotion_lcmtypes STATIC ${sm_lcm_c_sources})
# Installed as bot_core's are: include/lcmtypes/selfmotion_*.h beside
# include/lcmtypes/selfmotion/*.hpp, one include folder for both.
target_include_directories(selfmotion_lcmtypes SYSTEM PUBLIC $<BUILD_INTERFACE:${SM_LCMTYPES_DIR}/c>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/lcmtypes>)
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
set_target_properties(selfmotion_lcmtypes PROPERTIES EXPORT_NAME lcmtypes)
add_library(selfmotion::lcmtypes ALIAS selfmotion_lcmtypes)

# The C++ types: lcm-gen's headers, an INTERFACE target that links LCM (its
# lcm-cpp.hpp wraps liblcm) and carries the same aliasing option, for the
# same punning, now in templates.
add_custom_target(selfmotion_lcmtypes_cpp_headers ALL DEPENDS ${sm_lcm_cpp_headers})
add_library(selfmotion_lcmtypes_cpp INTERFACE)
add_dependencies(selfmotion_lcmtypes_cpp selfmotion_lcmtypes_cpp_headers)
target_include_directories(selfmotion_lcmtypes_cpp SYSTEM INTERFACE $<BUILD_INTERFACE:${SM_LCMTYPES_DIR}/cpp>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/lcmtypes>)
target_compile_options(selfmotion_lcmtypes_cpp INTERFACE -fno-strict-aliasing)
target_link_libraries(selfmotion_lcmtypes_cpp INTERFACE lcm)
set_target_properties(selfmotion_lcmtypes_cpp PROPERTIES EXPORT_NAME lcmtypes-cpp)
add_library(selfmotion::lcmtypes-cpp ALIAS selfmotion_lcmtypes_cpp)

add_custom_target(selfmotion_lcmtypes_python ALL DEPENDS ${sm_lcm_py_sources})

install(TARGETS selfmotion_lcmtypes selfmotion_lcmtypes_cpp EXPORT selfmotionTargets)
install(FILES ${sm_lcm_c_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lcmtypes)
install(DIRECTORY ${SM_LCMTYPES_DIR}/cpp/selfmotion DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lcmtypes)
install(DIRECTORY ${SM_LCMTYPES_DIR}/python/selfmotion DESTINATION ${SM_INSTALL_PYTHONDIR}
  PATTERN __pycache__ EXCLUDE)
install(FILES ${SM_LCM_TYPES} DESTINATION ${CMAKE_INSTALL_DATADIR}/selfmotion/lcmtypes)

# The jar, for lcm-spy (selfmotion-spy), when there is a JDK to build it.
find_package(Java 11 COMPONENTS Development)
if(Java_FOUND)
  include(UseJava)
  add_jar(selfmotion_lcmtypes_jar SOURCES ${sm_lcm_java_sources} INCLUDE_JARS lcm-java
    OUTPUT_NAME selfmotion_lcmtypes OUTPUT_DIR ${SM_LCMTYPES_DIR})
  install_jar(selfmotion_lcmtypes_jar DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
else()
  message(STATUS "No JDK found: the types' jar and selfmotion-spy are skipped")
endif()
