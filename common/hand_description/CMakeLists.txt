# handrig_hand_description: the three-fingered hand's geometry (each finger a 6R arm in
# product-of-exponentials form, its base pose, the F/T sensor's mounting) and the placement of the
# fingertips on a sphere, and the tactile array's taxel layout (tactile_layout.hpp). The plant
# simulates this hand, the controller drives it; both read the same description, so neither has
# to know the other.
add_library(handrig_hand_description src/hand_model.cpp src/tactile_layout.cpp)
add_library(handrig::hand_description ALIAS handrig_hand_description)
target_include_directories(handrig_hand_description PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_hand_description PUBLIC handrig::kinematics PRIVATE handrig::build_options)
target_compile_features(handrig_hand_description PUBLIC cxx_std_20)

# Expected values: fingertip poses written out by hand for the home and a waist-turned
# configuration; IK placement against the contact sites it was asked for.
handrig_add_gtest(hand_model_test SOURCES tests/hand_model_test.cpp LIBS handrig::hand_description)
handrig_add_gtest(tactile_layout_test SOURCES tests/tactile_layout_test.cpp LIBS handrig::hand_description)
