# The CMake package a downstream project finds with find_package(selfmotion):
# share/selfmotion/cmake/, relocatable (every path in it is relative to the
# prefix), with selfmotion::core, ::json, ::lcm, ::lcmtypes (C),
# ::lcmtypes-cpp, the two programs and selfmotion_add_log_test().
include(CMakePackageConfigHelpers)
set(SM_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/selfmotion/cmake)
configure_package_config_file(selfmotionConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/selfmotionConfig.cmake INSTALL_DESTINATION ${SM_CMAKE_DIR}
  PATH_VARS CMAKE_INSTALL_DATADIR)
# Versions before 1.0 promise nothing between minor versions.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/selfmotionConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(EXPORT selfmotionTargets NAMESPACE selfmotion:: DESTINATION ${SM_CMAKE_DIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/selfmotionConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/selfmotionConfigVersion.cmake selfmotionLogTest.cmake
  DESTINATION ${SM_CMAKE_DIR})
