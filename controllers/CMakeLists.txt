# controllers/: the computation of the manipulation controller, knowing no CAN.
# gfo/ is the grasping-force optimizer (Eigen only); gfo_flow/ integrates its continuous flow with
# SUNDIALS; gfo_cli/ is the `gfo` command; gfo_python/ the Python module `handrig_gfo` (pybind11);
# grasp_controller/ the controller's cycle and phases.
# manipulation/ is the contact kinematics, the law (53) and the joint mapping (no CAN).
# bus_hand/ is the hand on the bus as the controller meets it (BusMaster + proxies behind the
# grasp controller's hand interface): the one part here that speaks CAN, built only with drivers/.
foreach(part gfo gfo_flow gfo_cli gfo_python grasp_controller manipulation bus_hand)
  if(part STREQUAL "bus_hand" AND NOT HANDRIG_WITH_DRIVERS)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
