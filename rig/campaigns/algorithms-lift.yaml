# Every optimizer of the paper (and the dual Newton method) in the loop of the paper's lift (Figs. 15, 19),
# in both representations of the friction cones (HHM, BHM), point contacts with friction. The
# paper ran its five algorithms on its hand; here the plant is the emulated one, in process.
#   rig sweep rig/campaigns/algorithms-lift.yaml && rig report campaigns/algorithms-lift
campaign: algorithms-lift
description: >
  The six optimizers x HHM and BHM in the paper's lift, graded against the plant's truth.
experiment: ../experiments/paper-lift.yaml
mode: in-process
time_limit_s: 300
axes:
  controller.algorithm: [dikin-euclidean, dikin-riemannian, newton-estimated, newton-recursive, interior-point, dual-newton]
  controller.representation: [hhm, bhm]
