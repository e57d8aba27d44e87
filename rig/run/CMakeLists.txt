# handrig::rig_run: `rig run` for manipulation experiments: on the bus (the bus runner starts
# `rig emulate`, `rig control` and candump as supervised processes on SocketCAN, the bus given by
# rig/bus/with_can_bus.sh where none is named), in process (rig_loop::InProcessRun recorded
# through rig/record), or on the in-process bus (rig_virtual_bus::VirtualBusRun, --virtual-bus).
find_package(yaml-cpp REQUIRED)
add_library(handrig_rig_run src/check.cpp src/in_process_runner.cpp src/bus_runner.cpp src/virtual_bus_runner.cpp
  src/single_process_record.cpp src/emulated_faults.cpp
  src/child_process.cpp src/run_progress.cpp src/run_watchdog.cpp)
add_library(handrig::rig_run ALIAS handrig_rig_run)
target_include_directories(handrig_rig_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_rig_run
  PUBLIC handrig::rig_experiment handrig::rig_resolve handrig::rig_loop handrig::rig_record handrig::rig_support yaml-cpp
  PRIVATE handrig::can handrig::rig_virtual_bus handrig::build_options)
target_compile_features(handrig_rig_run PUBLIC cxx_std_20)

# The shipped manipulation experiments run for real in process (paper-lift, paper-regrasp,
# fault-ft-lost; ~1 s of CPU each), checked against the paper's limits and the documented
# reactions, and `rig report` on the lift.
add_test(NAME rig_run_in_process_test
         COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/rig_run_in_process_test.py
                 $<TARGET_FILE:rig> ${CMAKE_SOURCE_DIR}/rig/experiments)
set_tests_properties(rig_run_in_process_test PROPERTIES TIMEOUT 600)

# `rig run` with no interface named, from outside the bus it provides (User-Mode Linux here): the
# progress line on a terminal and none into a pipe, Ctrl-C relayed to the run inside. Boots User-
# Mode Linux twice (label vcan: one bus at a time).
add_test(NAME rig_run_bus_test
         COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/rig_run_bus_test.py
                 $<TARGET_FILE:rig> ${CMAKE_SOURCE_DIR}/rig/experiments)
set_tests_properties(rig_run_bus_test PROPERTIES LABELS vcan TIMEOUT 900 RESOURCE_LOCK handrig_vcan_bus)

# SIGKILL of `rig run` on the bus leaves no process of the run and a summary that never turns
# `completed` (rig/run/src/run_watchdog.hpp). rig_run_kill_test: the bus with_can_bus.sh provides
# (User-Mode Linux here), killed at the run directory's appearance and while manipulating.
# rig_run_kill_native_test: inside a bus (under with_can_bus.sh), the runner on named interfaces
# and the runner in with_can_bus.sh's native path. Each boots User-Mode Linux twice or once.
add_test(NAME rig_run_kill_test
         COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/rig_run_kill_test.py
                 $<TARGET_FILE:rig> ${CMAKE_SOURCE_DIR}/rig/experiments)
add_test(NAME rig_run_kill_native_test
         COMMAND bash ${CMAKE_SOURCE_DIR}/rig/bus/with_can_bus.sh
                 ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/rig_run_kill_test.py
                 $<TARGET_FILE:rig> ${CMAKE_SOURCE_DIR}/rig/experiments --native)
set_tests_properties(rig_run_kill_test rig_run_kill_native_test PROPERTIES
                     LABELS vcan TIMEOUT 900 RESOURCE_LOCK handrig_vcan_bus)
