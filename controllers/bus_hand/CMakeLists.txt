# handrig_bus_hand: the hand on the bus as the grasp controller meets it (BusHand, a
# grasp_controller::HandInterface): BusMaster (NMT master, SYNC and heartbeat producer) per channel and
# the nine device proxies of drivers/nodes; read = SYNC, wait for this SYNC's TPDOs, readings
# with their freshness; write = the set-points as RPDOs. Built only with drivers/ (the caller's
# CMakeLists checks it). Its tests against the emulated hand live in rig/control/tests (rig/
# links the plant models; controllers/ never does).
add_library(handrig_bus_hand src/bus_hand.cpp)
add_library(handrig::bus_hand ALIAS handrig_bus_hand)
target_include_directories(handrig_bus_hand PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_bus_hand
  PUBLIC handrig::grasp_controller handrig::nodes
  PRIVATE handrig::build_options)
target_compile_features(handrig_bus_hand PUBLIC cxx_std_20)
