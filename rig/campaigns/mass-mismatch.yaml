# Model mismatch, mass: the object's mass as the controller believes it, from 40 % too light to
# 40 % too heavy (the plant's ball weighs 0.6 kg), in the paper's lift, at the paper's compliance
# and at half of it.
#   rig sweep rig/campaigns/mass-mismatch.yaml && rig report campaigns/mass-mismatch
campaign: mass-mismatch
description: >
  The controller's object mass from -40 % to +40 % of the plant's 0.6 kg, at two compliances.
experiment: ../experiments/paper-lift.yaml
mode: in-process
time_limit_s: 300
axes:
  controller.object_mass_kg: {from: 0.36, to: 0.84, step: 0.06}
  controller.compliance_m_per_n_s: [0.0005, 0.001]
