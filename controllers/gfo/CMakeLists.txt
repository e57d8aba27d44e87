# handrig_gfo: the grasping-force optimizer. Eigen is its only dependency, by design: it must
# be usable without the rest of the rig and knows nothing of CAN, time or devices.
add_library(handrig_gfo
  src/grasp.cpp
  src/formulation.cpp
  src/solver.cpp
  src/initial_point.cpp
  src/interior_point.cpp
  src/dual_newton.cpp)
add_library(handrig::gfo ALIAS handrig_gfo)
target_include_directories(handrig_gfo PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The project's settings stay in this build: an installed handrig::gfo carries none of them.
target_link_libraries(handrig_gfo PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:handrig::build_options>)
target_compile_features(handrig_gfo PUBLIC cxx_std_20)
# A static library that shared objects (a user's plugin, the Python module) can link.
set_target_properties(handrig_gfo PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME gfo)

# `cmake --install BUILD [--component gfo]`: the library, its headers, a CMake package
# (find_package(handrig COMPONENTS gfo) -> handrig::gfo, with a version file) and handrig-gfo.pc.
include(CMakePackageConfigHelpers)
set(HANDRIG_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/handrig)
install(TARGETS handrig_gfo EXPORT handrig-gfo-targets COMPONENT gfo
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT gfo)
install(EXPORT handrig-gfo-targets NAMESPACE handrig:: DESTINATION ${HANDRIG_CMAKE_INSTALL_DIR} COMPONENT gfo)
configure_package_config_file(cmake/handrig-config.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/handrig-config.cmake
                              INSTALL_DESTINATION ${HANDRIG_CMAKE_INSTALL_DIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/handrig-config-version.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
file(RELATIVE_PATH HANDRIG_PC_TO_PREFIX /root/${CMAKE_INSTALL_LIBDIR}/pkgconfig /root)
configure_file(cmake/handrig-gfo.pc.in ${CMAKE_CURRENT_BINARY_DIR}/handrig-gfo.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/handrig-config.cmake ${CMAKE_CURRENT_BINARY_DIR}/handrig-config-version.cmake
        DESTINATION ${HANDRIG_CMAKE_INSTALL_DIR} COMPONENT gfo)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/handrig-gfo.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT gfo)

add_subdirectory(tests)
add_subdirectory(bench)
