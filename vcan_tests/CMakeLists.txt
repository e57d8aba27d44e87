# Tests that need a real SocketCAN bus. Each executable runs whole under with_can_bus.sh, which
# provides the bus natively (vcan) or by booting User-Mode Linux; one boot costs ~4 s, so the
# executable is one ctest test (label vcan), not one test per case. A run without a bus fails.
set(HANDRIG_VCAN_RUNNER ${CMAKE_SOURCE_DIR}/rig/bus/with_can_bus.sh)

function(handrig_add_vcan_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE handrig::can GTest::gtest_main handrig::build_options)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME ${name}
           COMMAND ${HANDRIG_VCAN_RUNNER} --workdir ${CMAKE_CURRENT_BINARY_DIR} -- $<TARGET_FILE:${name}>)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  # RESOURCE_LOCK: each run boots a kernel with its own CPU appetite; on a 2-core machine two at
  # once only make both slower and the timing-sensitive checks noisier.
  set_tests_properties(${name} PROPERTIES LABELS vcan TIMEOUT ${ARG_TIMEOUT} RESOURCE_LOCK handrig_vcan_bus)
endfunction()

# allocation_counter.cpp replaces the global operator new to prove send/receive allocate nothing.
handrig_add_vcan_test(vcan_socketcan_test SOURCES vcan_socketcan_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/../drivers/can/tests/allocation_counter.cpp)
target_include_directories(vcan_socketcan_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../drivers/can/tests)
handrig_add_vcan_test(vcan_interop_test SOURCES vcan_interop_test.cpp)
target_compile_definitions(vcan_interop_test PRIVATE
  HANDRIG_READ_CANDUMP_LOG_PY="${CMAKE_CURRENT_SOURCE_DIR}/read_candump_log.py"
  HANDRIG_PYTHON_CAN_SEND_PY="${CMAKE_CURRENT_SOURCE_DIR}/python_can_send.py")
handrig_add_vcan_test(vcan_txqueue_test SOURCES vcan_txqueue_test.cpp)
handrig_add_vcan_test(vcan_soak_test SOURCES vcan_soak_test.cpp TIMEOUT 600)

# Device nodes and controller proxies (drivers/nodes) on the real bus.
handrig_add_vcan_test(vcan_nodes_test SOURCES vcan_nodes_test.cpp)
target_link_libraries(vcan_nodes_test PRIVATE handrig::nodes)
target_include_directories(vcan_nodes_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../drivers/nodes/tests)
handrig_add_vcan_test(vcan_nodes_interop_test SOURCES vcan_nodes_interop_test.cpp)
target_link_libraries(vcan_nodes_interop_test PRIVATE handrig::nodes)
target_include_directories(vcan_nodes_interop_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../drivers/nodes/tests)
target_compile_definitions(vcan_nodes_interop_test PRIVATE
  HANDRIG_PYTHON_CAN_NODE_BRINGUP_PY="${CMAKE_CURRENT_SOURCE_DIR}/python_can_node_bringup.py")

# The bus benchmark: not a test (its figures describe the machine, not correctness). Run it with
#   cmake --build <build> --target run_vcan_bench
add_executable(vcan_bench vcan_bench.cpp)
target_link_libraries(vcan_bench PRIVATE handrig::can handrig::build_options)
add_custom_target(run_vcan_bench
  COMMAND ${HANDRIG_VCAN_RUNNER} --workdir ${CMAKE_CURRENT_BINARY_DIR} -- $<TARGET_FILE:vcan_bench>
  DEPENDS vcan_bench USES_TERMINAL)

# `rig emulate` (plant_models/emulator, rig/emulate) as its own process, this test as the
# controller, in lockstep over the real bus; it also prints the SYNC rate. The rate over more
# SYNCs (not a test):  cmake --build <build> --target run_vcan_emulator_bench
if(TARGET rig AND TARGET handrig::emulator)
  handrig_add_vcan_test(vcan_emulator_test SOURCES vcan_emulator_test.cpp TIMEOUT 600)
  target_link_libraries(vcan_emulator_test PRIVATE handrig::nodes handrig::hand_description)
  target_include_directories(vcan_emulator_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../drivers/nodes/tests)
  target_compile_definitions(vcan_emulator_test PRIVATE HANDRIG_RIG_EXE="$<TARGET_FILE:rig>")
  add_dependencies(vcan_emulator_test rig)
  add_custom_target(run_vcan_emulator_bench
    COMMAND ${CMAKE_COMMAND} -E env HANDRIG_TEST_EMULATOR_CYCLES=5000
            ${HANDRIG_VCAN_RUNNER} --workdir ${CMAKE_CURRENT_BINARY_DIR} -- $<TARGET_FILE:vcan_emulator_test>
    DEPENDS vcan_emulator_test rig USES_TERMINAL)
endif()

# SDO on `rig emulate`'s nine devices with an independent client (python-can raw frames, not the
# project's code): expedited and segmented transfers both ways, every abort code the servers give,
# identity, PDO records and power-on values against the committed EDS files (configparser).
if(TARGET rig AND TARGET handrig::emulator)
  add_test(NAME vcan_sdo_python_test
           COMMAND ${HANDRIG_VCAN_RUNNER} --workdir ${CMAKE_CURRENT_BINARY_DIR} --
                   ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/vcan_sdo_python_test.py $<TARGET_FILE:rig>
                   ${CMAKE_SOURCE_DIR}/docs/eds)
  set_tests_properties(vcan_sdo_python_test PROPERTIES LABELS vcan TIMEOUT 600 RESOURCE_LOCK handrig_vcan_bus)
endif()

# `rig run` on the real bus: the bus runner starts `rig emulate`, `rig control` and candump as
# processes on the interface and supervises them. The paper's lift within its limits, the bus log
# replayed by canplayer, the two fault experiments' documented reaction, an emulator killed
# mid-run, a Ctrl-C, bus_per_finger on three interfaces and --no-emulator against an emulator the
# test starts (about 3 min under User-Mode Linux).
if(TARGET rig AND TARGET handrig::rig_control)
  add_test(NAME vcan_rig_run_test
           COMMAND ${HANDRIG_VCAN_RUNNER} --workdir ${CMAKE_CURRENT_BINARY_DIR} --
                   ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/vcan_rig_run_test.py $<TARGET_FILE:rig>
                   ${CMAKE_SOURCE_DIR}/rig/experiments)
  set_tests_properties(vcan_rig_run_test PROPERTIES LABELS vcan TIMEOUT 1200 RESOURCE_LOCK handrig_vcan_bus)
  # `rig run --realtime` on the bus at the shortest period User-Mode Linux sustains (20 ms), with
  # its stated budget of misses (about 15 s).
  add_test(NAME vcan_rig_realtime_test
           COMMAND ${HANDRIG_VCAN_RUNNER} --workdir ${CMAKE_CURRENT_BINARY_DIR} --
                   ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/vcan_rig_realtime_test.py $<TARGET_FILE:rig>
                   ${CMAKE_SOURCE_DIR}/rig/experiments)
  # Real time: it judges the machine's timing, so nothing of the suite runs beside it (RUN_SERIAL);
  # a busy machine (another build, a second suite) makes it miss its budget.
  set_tests_properties(vcan_rig_realtime_test PROPERTIES LABELS vcan TIMEOUT 600 RESOURCE_LOCK handrig_vcan_bus RUN_SERIAL TRUE)
endif()

# `rig sdo`, `rig nmt`, `rig scan` against a test SDO server (vcan_canopen_test_server, two nodes
# over BufferObjectDictionary, not the emulator's device nodes), in one boot.
if(TARGET rig)
  add_executable(vcan_canopen_test_server vcan_canopen_test_server.cpp)
  target_link_libraries(vcan_canopen_test_server PRIVATE handrig::can handrig::canopen_codec handrig::build_options)
  add_test(NAME vcan_canopen_tools_test
           COMMAND ${HANDRIG_VCAN_RUNNER} --workdir ${CMAKE_CURRENT_BINARY_DIR} --
                   ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/vcan_canopen_tools_test.py $<TARGET_FILE:rig>
                   $<TARGET_FILE:vcan_canopen_test_server>)
  set_tests_properties(vcan_canopen_tools_test PROPERTIES LABELS vcan TIMEOUT 600 RESOURCE_LOCK handrig_vcan_bus)
endif()
