# handrig_plant_sensors: the force/torque sensor and the 16x16 tactile fingertip as pure functions
# of the simulated contact (plus a seeded noise generator). Eigen, and the hand description for
# the tactile array's taxel layout.
add_library(handrig_plant_sensors src/ft_sensor.cpp src/tactile_array.cpp)
add_library(handrig::plant_sensors ALIAS handrig_plant_sensors)
target_include_directories(handrig_plant_sensors PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_plant_sensors PUBLIC handrig::kinematics handrig::hand_description PRIVATE handrig::build_options)
target_compile_features(handrig_plant_sensors PUBLIC cxx_std_20)

# Expected values: the wrench a known force exerts, Hertz's closed form for the footprint.
handrig_add_gtest(ft_sensor_test SOURCES tests/ft_sensor_test.cpp LIBS handrig::plant_sensors)
handrig_add_gtest(tactile_array_test SOURCES tests/tactile_array_test.cpp LIBS handrig::plant_sensors)
