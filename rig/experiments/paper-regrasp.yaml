# The paper's second experiment (Section VIII-C, Figs. 16-18): the lift's motion, stopping in
# 7 s, while the contacts move to three symmetric points of the great circle u_o = 0. Not
# runnable yet, like paper-lift.yaml (refused with exit status 2); provisional schema.
experiment: paper-regrasp
kind: manipulation
description: >
  Tracking of the desired contact coordinates (v_oi on the object, v_fi on the fingertips) with
  constant contact angles psi_i.
manipulation:
  task: regrasp
  object: {shape: sphere, radius_m: 0.122}
  initial_contacts_deg: [[0, 151.8], [0, -94.5], [0, 34.5]]
  final_contacts_deg: [[0, 120], [0, 0], [0, -120]]
  motion: {twist: [0, 0, 1, 0, 0, 0], distance_m: 0.100, duration_s: 7.0}
  control_period_s: 0.001
