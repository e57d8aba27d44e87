# The paper's second experiment (Section VIII-C, Figs. 16-18): the lift's motion, stopping in
# 7 s, while the contacts roll to three symmetric points of the great circle u_o = 0. Runs on
# the bus (`rig run rig/experiments/paper-regrasp.yaml`) or in process (`--in-process`).
experiment: paper-regrasp
kind: manipulation
description: >
  Tracking of the desired contact coordinates (v_oi on the object, v_fi on the fingertips) with
  constant contact angles psi_i; the contacts end 2 pi / 3 apart on u_o = 0.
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
  phases: {grasp_settle_s: 0.5, motion_duration_s: 7.0, hold_s: 0.5}
  # The goal: the three symmetric points of u_o = 0 nearest the start (manipulation::symmetric_equator_goals).
  motion: {twist: [0, 0, 1, 0, 0, 0], amount: 0.100, regrasp: true}
