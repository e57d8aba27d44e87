# handrig_manipulation: the manipulation controller's computation (paper Sec. VII, law (53)) as a
# library that knows no CAN, no clock and no plant: contact state from the tactile image and the
# F/T sensor, Montana's contact kinematics for a sphere held by spherical fingertips, the desired
# fingertip twists of (53), their mapping to joint commands, and the object and contact
# trajectories. Links the kinematics and the hand description only (plus gfo's public contact
# types for the contact model); never drivers/, plant_models/ or the optimizer's internals.
add_library(handrig_manipulation
  src/contact_kinematics.cpp
  src/contact_state.cpp
  src/joint_mapping.cpp
  src/object_estimate.cpp
  src/trajectory.cpp
  src/controller.cpp)
add_library(handrig::manipulation ALIAS handrig_manipulation)
target_include_directories(handrig_manipulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_manipulation
  PUBLIC Eigen3::Eigen handrig::kinematics handrig::hand_description
  PRIVATE handrig::build_options)
target_compile_features(handrig_manipulation PUBLIC cxx_std_20)

# Expected values: closed forms and finite differences of the charts, an independent numerical
# simulation of pure rolling (Montana), finite differences of the composed motion (law (53)) and
# of forward kinematics (Jacobians), hand-derived limits, the trajectories' closed forms, and the
# plant's tactile model (an independent source) for the estimator's accuracy.
handrig_add_gtest(manipulation_contact_kinematics_test SOURCES tests/contact_kinematics_test.cpp
  LIBS handrig::manipulation)
handrig_add_gtest(manipulation_law_test SOURCES tests/law_test.cpp LIBS handrig::manipulation)
handrig_add_gtest(manipulation_joint_mapping_test SOURCES tests/joint_mapping_test.cpp
  LIBS handrig::manipulation)
handrig_add_gtest(manipulation_object_estimate_test SOURCES tests/object_estimate_test.cpp
  LIBS handrig::manipulation)
handrig_add_gtest(manipulation_trajectory_test SOURCES tests/trajectory_test.cpp LIBS handrig::manipulation)
handrig_add_gtest(manipulation_contact_state_test SOURCES tests/contact_state_test.cpp
  LIBS handrig::manipulation handrig::plant_sensors)
handrig_add_gtest(manipulation_controller_test SOURCES tests/controller_test.cpp LIBS handrig::manipulation)
# Replaces malloc for its own process to count allocations (as plant_models/hand_plant does); out of the
# sanitizer build, whose allocator cannot be interposed.
if(NOT HANDRIG_SANITIZE)
  handrig_add_gtest(manipulation_alloc_test SOURCES tests/controller_alloc_test.cpp LIBS handrig::manipulation handrig::malloc_counter)
endif()

add_subdirectory(bench)
