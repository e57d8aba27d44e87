# Every optimizer in the loop of the paper's lift with soft-finger contacts: the plant's skin holds
# a moment about each contact normal of up to 5 mm times the normal force (ODE's spinning
# friction), and the controller's optimizer and law model the same (contact_model: soft, a
# 4-dimensional force per contact). Both representations of the cones (HHM, BHM).
#   rig sweep rig/campaigns/algorithms-lift-soft.yaml && rig report campaigns/algorithms-lift-soft
campaign: algorithms-lift-soft
description: >
  The six optimizers x HHM and BHM in the paper's lift with soft-finger contacts (the skin's
  torsional friction 5 mm, the controller's model the same), graded against the plant's truth.
experiment: ../experiments/paper-lift.yaml
mode: in-process
time_limit_s: 300
set:
  plant.mu_torsion_m: 0.005
  controller.contact_model: soft
  controller.mu_torsion_m: 0.005
axes:
  controller.algorithm: [dikin-euclidean, dikin-riemannian, newton-estimated, newton-recursive, interior-point, dual-newton]
  controller.representation: [hhm, bhm]
