# plant_models/: the emulated hand and object. Each subfolder is one target with one job (the
# kinematics and the hand's description they share with the controller are in common/):
#   servo/       handrig::joint_servo  joint motor + servo dynamics integrated by SUNDIALS CVODE
#   contact/     handrig::contact_world object, kinematic fingertips and contact in ODE
#   sensors/     handrig::plant_sensors F/T sensor and 16x16 tactile array models (Eigen only)
#   hand/        handrig::hand_plant   the three-fingered hand: owns one world, steps it per SYNC
#   emulator/    handrig::emulator the device nodes of drivers/nodes bound to one HandPlant
#                (built only with drivers/, which it links)
# ODE and SUNDIALS are linked PRIVATE and appear in no public header: nothing outside the .cpp
# files of contact/ and servo/ can include them. The plant models know no controller, and none but
# emulator/ (whose job is to put the plant on the bus) knows CAN.
foreach(part servo contact sensors hand emulator)
  if(part STREQUAL "emulator" AND NOT HANDRIG_WITH_DRIVERS)
    continue()
  endif()
  add_subdirectory(${part})
endforeach()
