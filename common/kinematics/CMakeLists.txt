# handrig_kinematics: rigid motions and serial chains in product-of-exponentials form (Murray, Li,
# Sastry). Eigen only, so that the controller can reuse it without pulling in a simulator.
add_library(handrig_kinematics src/se3.cpp)
add_library(handrig::kinematics ALIAS handrig_kinematics)
target_include_directories(handrig_kinematics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_kinematics PUBLIC Eigen3::Eigen PRIVATE handrig::build_options)
target_compile_features(handrig_kinematics PUBLIC cxx_std_20)

add_subdirectory(tests)
