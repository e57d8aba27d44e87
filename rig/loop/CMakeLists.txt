# handrig_rig_loop: the rig's one control loop for every hand (control_loop.hpp: read, step,
# write, record, the end rule, the summary's common part), the plant in process as a hand
# (plant_hand.hpp), the in-process run (in_process.hpp), and the controller's cycle record as a
# signals.csv row (signals.hpp). Links the controller and the plant, which know nothing of each
# other.
add_library(handrig_rig_loop src/control_loop.cpp src/plant_hand.cpp src/in_process.cpp src/signals.cpp src/run_end.cpp)
add_library(handrig::rig_loop ALIAS handrig_rig_loop)
target_include_directories(handrig_rig_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_rig_loop
  PUBLIC handrig::grasp_controller handrig::hand_plant handrig::rig_record
  PRIVATE handrig::build_options)
target_compile_features(handrig_rig_loop PUBLIC cxx_std_20)

# Expected values: the paper's reported limits (force error < 1 N, object error < 1 mm) and the
# documented reactions to faults.
handrig_add_gtest(in_process_test SOURCES tests/in_process_test.cpp LIBS handrig::rig_loop)
# The end-of-run rule and the summary's common part on hand-made decision sequences (the rule of
# docs/run-directory.md), and the fault event's text.
handrig_add_gtest(run_end_test SOURCES tests/run_end_test.cpp LIBS handrig::rig_loop)
# The one loop against a scripted hand: read, step and write in order, the hand not ready, its
# failure, the cycle and time limits, the hand's sync key in the record (counted by hand).
handrig_add_gtest(control_loop_test SOURCES tests/control_loop_test.cpp LIBS handrig::rig_loop)
