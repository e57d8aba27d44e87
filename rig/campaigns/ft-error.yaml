# Model mismatch, sensing: the fingertip F/T sensors' white noise and a bias on every reading (in
# the sensor frame), five noise seeds each, in the paper's lift. The sensor model's default noise
# is 0.02 N per force channel.
#   rig sweep rig/campaigns/ft-error.yaml && rig report campaigns/ft-error
campaign: ft-error
description: >
  F/T noise (0 to 0.5 N) and bias (none, 0.5 N tangential, 2 N along the sensor's z), 5 seeds each.
experiment: ../experiments/paper-lift.yaml
mode: in-process
time_limit_s: 300
axes:
  plant.ft.force_noise_n: [0.0, 0.02, 0.1, 0.5]
  plant.ft.force_bias_n: [[0, 0, 0], [0.5, 0, 0], [0, 0, 2.0]]
repeats: {key: plant.ft.seed, count: 5}
