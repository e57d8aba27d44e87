# handrig_joint_servo: each joint's motor and servo loop, J q'' + b q' = tau_motor + tau_ext, with
# a velocity-limited, torque-limited PD law, integrated by SUNDIALS CVODE (BDF, dense Newton with
# an analytic Jacobian) between SYNCs. SUNDIALS is PRIVATE: the public header shows only doubles.

add_library(handrig_joint_servo src/joint_servo.cpp)
add_library(handrig::joint_servo ALIAS handrig_joint_servo)
target_include_directories(handrig_joint_servo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_joint_servo
  PRIVATE handrig::sundials_handles
          handrig::build_options)
target_compile_features(handrig_joint_servo PUBLIC cxx_std_20)

# Expected values: the closed-form step response of the linear second-order servo model.
handrig_add_gtest(joint_servo_test SOURCES tests/joint_servo_test.cpp LIBS handrig::joint_servo)
