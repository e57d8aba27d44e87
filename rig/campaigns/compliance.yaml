# The compliance c of the velocity law (53), C_i = c [I 0]^T: from a tenth of the paper's 0.001
# to five times it, in the paper's lift. A larger c corrects a force error faster (the velocity
# law adds c times it), until the cycle cannot keep up; a smaller one lets the error grow.
#   rig sweep rig/campaigns/compliance.yaml && rig report campaigns/compliance
campaign: compliance
description: >
  The compliance c of (53) from 0.0001 to 0.005 m/(N s) in the paper's lift.
experiment: ../experiments/paper-lift.yaml
mode: in-process
time_limit_s: 300
axes:
  controller.compliance_m_per_n_s: [0.0001, 0.00025, 0.0005, 0.001, 0.002, 0.005]
