# The paper's first experiment (Section VIII-C, Figs. 15 and 19): lift the ball 100 mm along the
# palm's z axis in 10 s under rolling contact. On the bus (the emulated hand and the controller as
# two processes; User-Mode Linux where the kernel has no CAN):
#   rig run rig/experiments/paper-lift.yaml
# or with the controller and the plant in one process, no bus:
#   rig run rig/experiments/paper-lift.yaml --in-process
experiment: paper-lift
kind: manipulation
description: >
  Object moved 100 mm along the twist (0, 0, 1, 0, 0, 0) in 10 s; force tracking (Fig. 15) and
  object trajectory tracking (Fig. 19). Paper: force error < 1.0 N, position error < 1.0 mm.
plant:
  object: {shape: sphere, radius_m: 0.122, mass_kg: 0.6}
  mu: 0.5
grasp:
  # 0.40 m above the palm (docs/manipulation.md: clear of the wrists' singularity over the lift).
  object_center_m: [0, 0, 0.40]
  # alpha_oi(0) = (u, v) [deg]: (0, (5/6 + 1/100) pi), (0, (-1/2 - 1/40) pi), (0, (1/6 + 1/40) pi),
  # each given to the finger nearest in longitude.
  contacts_deg: [[0, 151.8], [0, -94.5], [0, 34.5]]
controller:
  algorithm: newton-recursive
  compliance_m_per_n_s: 0.001   # C_i = 0.001 [I_3x3 0]^T
  mu: 0.5
  control_period_s: 0.001
  phases: {grasp_settle_s: 0.5, motion_duration_s: 10.0, hold_s: 0.5}
  motion: {twist: [0, 0, 1, 0, 0, 0], amount: 0.100, regrasp: false}
