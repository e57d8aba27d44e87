# common/: leaf libraries that more than one part needs and that know nothing of CAN, simulation
# or control. Each is one target:
#   kinematics/        handrig::kinematics        SE(3), product-of-exponentials FK, Jacobians, IK (Eigen)
#   hand_description/  handrig::hand_description  the hand's geometry: fingers, bases, sensor mounts
#   sundials/          handrig::sundials_handles  RAII handles for SUNDIALS objects (header only)
#   testing/           handrig::malloc_counter    the allocation counter of the no-allocation tests
# The controller and the plant models both link these; these link nothing of the project's but
# each other, so the direction "controllers know no plant, plant models know no controller" holds.
foreach(part kinematics hand_description sundials testing)
  add_subdirectory(${part})
endforeach()
