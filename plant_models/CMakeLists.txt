# plant_models/: the emulated hand and object. Each subfolder is one target with one job (the
# kinematics and the hand's description they share with the controller are in common/):
#   joint_servo/    handrig::joint_servo    joint motor + servo dynamics integrated by SUNDIALS CVODE
#   contact_world/  handrig::contact_world  object, kinematic fingertips and contact in ODE
#   plant_sensors/  handrig::plant_sensors  F/T sensor and 16x16 tactile array models (Eigen only)
#   hand_plant/     handrig::hand_plant     the three-fingered hand: owns one world, steps it per SYNC
#   emulator/       handrig::emulator       the device nodes of drivers/nodes bound to one HandPlant
# Each folder's target, include path (handrig/<folder>/) and namespace (handrig::<folder>) carry
# the folder's name.
#                (built only with drivers/, which it links)
# ODE and SUNDIALS are linked PRIVATE and appear in no public header: nothing outside the .cpp
# files of contact_world/ and joint_servo/ can include them. The plant models know no controller, and none but
# emulator/ (whose job is to put the plant on the bus) knows CAN.
foreach(part joint_servo contact_world plant_sensors hand_plant emulator)
  if(part STREQUAL "emulator" AND NOT HANDRIG_WITH_DRIVERS)
    continue()
  endif()
  add_subdirectory(${part})
endforeach()
