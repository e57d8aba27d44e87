# The control period from 0.5 ms to 10 ms in the paper's lift, at the paper's compliance and at a
# quarter of it. The grasp-lost filter is set to 0.25 s for every run: it must outlast a tactile
# scan period (10 cycles, 0.1 s at 10 ms) or the experiment is refused.
#   rig sweep rig/campaigns/control-period.yaml && rig report campaigns/control-period
campaign: control-period
description: >
  The control period from 0.5 to 10 ms, at c = 0.001 and 0.00025 m/(N s).
experiment: ../experiments/paper-lift.yaml
mode: in-process
time_limit_s: 600
set:
  controller.grasp_lost.after_s: 0.25
axes:
  controller.control_period_s: [0.0005, 0.001, 0.002, 0.005, 0.01]
  controller.compliance_m_per_n_s: [0.001, 0.00025]
