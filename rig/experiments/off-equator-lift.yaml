# The paper's first experiment with every contact off the equator: the lift of paper-lift.yaml
# (100 mm along the palm's z axis in 10 s) from a grasp whose contacts lie 12 deg south, 8 deg
# north and 15 deg south (u_o = +12, -8, +15 deg: u_o > 0 is south, docs/manipulation.md
# "Charts"). It checks that the bus and the in-process run place the grasp alike (the same
# (u_o, v_o) -> contact site conversion) and that the controller tracks a grasp without the
# paper's symmetry. On the bus:
#   rig run rig/experiments/off-equator-lift.yaml
# in one process:
#   rig run rig/experiments/off-equator-lift.yaml --in-process
experiment: off-equator-lift
kind: manipulation
description: >
  paper-lift from contacts off the equator, u_o = (12, -8, 15) deg; the same limits as the paper's
  lift (force error < 1.0 N, position error < 1.0 mm).
plant:
  object: {shape: sphere, radius_m: 0.122, mass_kg: 0.6}
  mu: 0.5
grasp:
  object_center_m: [0, 0, 0.40]
  # (u_o, v_o) [deg], listed in the fingers' order (bases at 120, 0, -120 deg of longitude).
  contacts_deg: [[12, 151.8], [-8, 34.5], [15, -94.5]]
controller:
  algorithm: newton-recursive
  compliance_m_per_n_s: 0.001
  mu: 0.5
  control_period_s: 0.001
  phases: {grasp_settle_s: 0.5, motion_duration_s: 10.0, hold_s: 0.5}
  motion: {twist: [0, 0, 1, 0, 0, 0], amount: 0.100, regrasp: false}
