# handrig_hand_plant: the plant of the three-fingered hand described by handrig::hand_description;
# it owns one contact world, one servo bank and the sensors. ODE and SUNDIALS come in only through the
# PRIVATE-linked contact_world and joint_servo, whose headers do not mention them.
add_library(handrig_hand_plant src/hand_plant.cpp)
add_library(handrig::hand_plant ALIAS handrig_hand_plant)
target_include_directories(handrig_hand_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_hand_plant
  PUBLIC handrig::hand_description handrig::contact_world handrig::joint_servo handrig::plant_sensors
  PRIVATE handrig::build_options)
target_compile_features(handrig_hand_plant PUBLIC cxx_std_20)

# Expected values: static equilibrium of the symmetric grasp (G x = -f_gravity); the F/T reading
# against the simulated contact force.
handrig_add_gtest(hand_plant_test SOURCES tests/hand_plant_test.cpp LIBS handrig::hand_plant)

add_executable(hand_plant_bench bench/hand_plant_bench.cpp)
target_link_libraries(hand_plant_bench PRIVATE handrig::hand_plant benchmark::benchmark handrig::build_options)

# Replaces malloc for its own process to count allocations; kept apart from the other tests,
# and out of the sanitizer build, whose allocator cannot be interposed.
if(NOT HANDRIG_SANITIZE)
  handrig_add_gtest(hand_plant_alloc_test SOURCES tests/hand_plant_alloc_test.cpp LIBS handrig::hand_plant handrig::malloc_counter)
endif()
