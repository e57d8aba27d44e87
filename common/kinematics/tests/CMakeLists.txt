# Expected values: rotation and transform matrices written out by hand for simple poses, and
# finite differences of the forward kinematics for the Jacobians.
handrig_add_gtest(kinematics_se3_test SOURCES se3_test.cpp LIBS handrig::kinematics)
handrig_add_gtest(kinematics_poe_test SOURCES poe_test.cpp LIBS handrig::kinematics)
