# handrig_rig_virtual_bus: the controller against the emulated hand in one process over the
# in-process CAN bus (drivers/can's VirtualBus, with the wire's timing), lockstep on the bus's
# clock, through the rig's one loop: `rig run --virtual-bus` and the tests on the virtual bus.
add_library(handrig_rig_virtual_bus STATIC src/virtual_bus_run.cpp src/real_time_run.cpp)
add_library(handrig::rig_virtual_bus ALIAS handrig_rig_virtual_bus)
target_include_directories(handrig_rig_virtual_bus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_rig_virtual_bus
  PUBLIC handrig::bus_hand handrig::can handrig::emulator handrig::rig_control handrig::rig_experiment handrig::rig_loop
  PRIVATE handrig::rig_emulate handrig::rig_resolve handrig::build_options)
find_package(Threads REQUIRED)
target_link_libraries(handrig_rig_virtual_bus PRIVATE Threads::Threads)
target_compile_features(handrig_rig_virtual_bus PUBLIC cxx_std_20)

# The timing of the lockstep run on a wire against times counted by hand (a frame's bits, the
# arbitration order) and the layouts' verdicts of handrig-busload; the lift's results with and
# without a wire against the paper's limits.
handrig_add_gtest(rig_virtual_bus_test SOURCES tests/virtual_bus_run_test.cpp
  LIBS handrig::rig_virtual_bus handrig::rig_experiment handrig::canopen_busload yaml-cpp)
# The master's boot-up by SDO against the emulated devices.
handrig_add_gtest(rig_virtual_bus_boot_up_test SOURCES tests/boot_up_test.cpp
  LIBS handrig::rig_virtual_bus handrig::rig_experiment handrig::canopen_busload yaml-cpp)
target_compile_definitions(rig_virtual_bus_boot_up_test PRIVATE
  HANDRIG_EXPERIMENTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../experiments")
target_compile_definitions(rig_virtual_bus_test PRIVATE
  HANDRIG_EXPERIMENTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../experiments"
  HANDRIG_BUSLOAD_CONFIG_DIR="${CMAKE_SOURCE_DIR}/drivers/canopen/config")
