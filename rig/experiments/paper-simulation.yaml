# The paper's simulation (Liu, Xu and Li 2004, Section VIII-A; Figs. 4-14, Table III): a
# three-fingered grasp of a sphere, solved by every algorithm from a cold start, each iteration
# recorded. `rig run rig/experiments/paper-simulation.yaml`, then `rig report RUN_DIR`.
experiment: paper-simulation
kind: optimizer
description: >
  Five algorithms of the paper and the dual Newton method on the paper's simulation problem:
  R = 110 mm, mu = 0.5, f_o = (0, 0, -5.88, 0, 0, 0), C = I.
grasp:
  object: sphere
  radius_m: 0.110
  # alpha_oi = (u, v) in degrees, the paper's chart: u minus the latitude (u > 0 south), v the longitude
  # (the paper: alpha_o1 = (0, 2pi/3), alpha_o2 = (0, 0), alpha_o3 = (0, -2pi/3)).
  contacts:
    - {u_deg: 0, v_deg: 120, mu: 0.5, model: pcwf}
    - {u_deg: 0, v_deg: 0, mu: 0.5, model: pcwf}
    - {u_deg: 0, v_deg: -120, mu: 0.5, model: pcwf}
  wrench: [0, 0, -5.88, 0, 0, 0]   # f_o: force [N], torque [N m], object frame (600 g)
optimizer:
  algorithms: all                  # the paper's five and dual-newton
  representations: [hhm, bhm]      # Helmke-Hueper-Moore, Buss-Hashimoto-Moore
  stopping: [paper, tight]         # Table II's rules; d2 < 1e-10
  initial_point: gradient          # the paper's minimal-eigenvalue ascent (Section V), as its figures
  dikin_norm: g
  max_iterations: 500
  timing_repeats: 200              # timed solves per case (median and p99 in summary.json)
