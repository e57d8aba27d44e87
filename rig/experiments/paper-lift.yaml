# The paper's first experiment (Section VIII-C, Figs. 15 and 19): lift the ball 100 mm along the
# palm's z axis in 10 s under rolling contact. Not runnable yet: `rig run` refuses it (exit
# status 2) until the grasp controller (issue 5) and the emulated hand on the bus (issue 4)
# exist. The manipulation section records the paper's parameters; its schema is provisional and
# will be settled with the controller.
experiment: paper-lift
kind: manipulation
description: >
  Object moved 100 mm along the twist (0, 0, 1, 0, 0, 0) in 10 s; force tracking (Fig. 15) and
  object trajectory tracking (Fig. 19). Paper: force error < 1.0 N, position error < 1.0 mm.
manipulation:
  task: lift
  object: {shape: sphere, radius_m: 0.122}
  # alpha_oi(0) = (u, v) [deg]: (0, (5/6 + 1/100) pi), (0, (-1/2 - 1/40) pi), (0, (1/6 + 1/40) pi)
  initial_contacts_deg: [[0, 151.8], [0, -94.5], [0, 34.5]]
  motion: {twist: [0, 0, 1, 0, 0, 0], distance_m: 0.100, duration_s: 10.0}
  cost: "C_i = 0.001 [I_3x3 0]^T"   # only the normal force enters the cost
  control_period_s: 0.001
