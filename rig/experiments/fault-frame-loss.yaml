# Fault experiment (issue 6), on the bus only: from 2 s into the paper's lift, 5 % of the frames
# of finger 1's three devices (joint controller, F/T sensor, tactile array) are lost - in
# bus_per_finger, that finger's whole bus. The documented reaction (docs/controller.md,
# "Reactions"): a lost feedback or F/T frame makes that cycle's reading stale (the finger is not
# commanded on stale joint feedback; the force term is off on a stale F/T reading), and a lost
# heartbeat makes the heartbeat consumer report the device lost after 150 ms, which sends the
# controller to fault with cause device_lost: the motion stops, the other fingers hold.
#   rig run rig/experiments/fault-frame-loss.yaml
experiment: fault-frame-loss
kind: manipulation
description: >
  The paper's lift with 5 % frame loss on finger 1's devices from t = 2 s; the run goes on 1 s
  after the controller's fault to show the reaction.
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
  - {type: frame_loss, finger: 0, at_s: 2.0, fraction: 0.05}
run:
  run_on_after_fault_s: 1.0
