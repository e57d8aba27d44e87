# handrig_contact_world: the grasped object (a free rigid sphere), kinematic hemispherical fingertips
# and their compliant Coulomb contacts, simulated with the Open Dynamics Engine. ODE is linked
# PRIVATE and none of its headers is included by include/: users see kinematics::Se3 and Eigen only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

add_library(handrig_contact_world src/contact_world.cpp)
add_library(handrig::contact_world ALIAS handrig_contact_world)
target_include_directories(handrig_contact_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_contact_world
  PUBLIC handrig::kinematics
  PRIVATE PkgConfig::ODE handrig::build_options)
target_compile_features(handrig_contact_world PUBLIC cxx_std_20)

# Expected values: free fall z0 - g t^2 / 2; the static contact force k * depth; bitwise replay.
handrig_add_gtest(contact_world_test SOURCES tests/contact_world_test.cpp LIBS handrig::contact_world)
