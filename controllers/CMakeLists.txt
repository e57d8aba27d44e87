# controllers/: the computation of the manipulation controller, knowing no CAN.
# gfo/ is the grasping-force optimizer (Eigen only); gfo_flow/ integrates its continuous flow with
# SUNDIALS; gfo_cli/ is the `gfo` command; gfo_python/ the Python module `handrig_gfo` (pybind11);
# grasp_controller/ the controller's cycle and phases.
# manipulation/ is the contact kinematics, the law (53) and the joint mapping (no CAN).
# controller_node/ is the controller on the bus (BusMaster + proxies + GraspController): it is the
# one part here that speaks CAN, built only with drivers/.
foreach(part gfo gfo_flow gfo_cli gfo_python grasp_controller manipulation controller_node)
  if(part STREQUAL "controller_node" AND NOT HANDRIG_WITH_DRIVERS)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
