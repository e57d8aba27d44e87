# drivers/nodes: the two sides of every device of the hand that share the protocol's codecs and
# nothing else: device nodes (the device's face on the bus, written against a small hardware
# interface) and controller proxies (the rig controller's view of each device, plus BusMaster).
# Both get time and frames from their caller; neither owns a clock or a socket.
add_library(handrig_nodes STATIC
  src/device_node.cpp
  src/joint_controller_node.cpp
  src/force_torque_node.cpp
  src/tactile_node.cpp
  src/device_proxy.cpp
  src/joint_controller_proxy.cpp
  src/force_torque_proxy.cpp
  src/tactile_proxy.cpp
  src/bus_master.cpp
  src/sdo_requester.cpp)
add_library(handrig::nodes ALIAS handrig_nodes)
target_include_directories(handrig_nodes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_nodes PUBLIC handrig::can handrig::canopen_codec PRIVATE handrig::build_options)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  foreach(unit device_node joint_controller_node force_torque_node tactile_node
          joint_controller_proxy force_torque_proxy tactile_proxy bus_master hand_lockstep
          fault_injection arrival_book staleness_budget node_sdo sdo_requester node_power_on)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${unit}.cpp)
      handrig_add_gtest(nodes_test_${unit} SOURCES tests/test_${unit}.cpp LIBS handrig::nodes)
      target_include_directories(nodes_test_${unit} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    endif()
  endforeach()
  # The cyclic path of nodes, proxies and master allocates nothing (operator new counted).
  handrig_add_gtest(nodes_test_no_allocation
    SOURCES tests/test_no_allocation.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../can/tests/allocation_counter.cpp
    LIBS handrig::nodes)
  target_include_directories(nodes_test_no_allocation PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests
                             ${CMAKE_CURRENT_SOURCE_DIR}/../can/tests)
endif()
