# Fault experiment (issue 6): finger 1's force/torque sensor is lost mid-lift (5 s into the
# paper's lift). The documented reaction (docs/controller.md, "Reactions"): the controller goes
# to fault with cause device_lost, the object's motion stops where it is, the other two fingers
# keep regulating their last admissible forces and the finger with the lost device is sent
# nothing; the object is not dropped. In process the sensor's readings stop and the finger's
# devices are reported lost, as the heartbeat consumer would report them on the bus.
# On the bus the emulator silences the sensor (its frames and heartbeat stop).
#   rig run rig/experiments/fault-ft-lost.yaml             (on the bus)
#   rig run rig/experiments/fault-ft-lost.yaml --in-process
experiment: fault-ft-lost
kind: manipulation
description: >
  The paper's lift with finger 1's F/T sensor lost at t = 5 s (finger index 0); the run goes on
  1 s after the fault to show the reaction.
plant:
  object: {shape: sphere, radius_m: 0.122, mass_kg: 0.6}
  mu: 0.5
grasp:
  object_center_m: [0, 0, 0.40]
  contacts_deg: [[0, 151.8], [0, -94.5], [0, 34.5]]
controller:
  algorithm: newton-recursive
  compliance_m_per_n_s: 0.001
  mu: 0.5
  control_period_s: 0.001
  phases: {grasp_settle_s: 0.5, motion_duration_s: 10.0, hold_s: 0.5}
  motion: {twist: [0, 0, 1, 0, 0, 0], amount: 0.100, regrasp: false}
faults:
  - {type: ft_lost, finger: 0, at_s: 5.0}
run:
  run_on_after_fault_s: 1.0
