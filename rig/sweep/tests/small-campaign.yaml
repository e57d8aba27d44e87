# The tests' campaign: four short lifts (1 s of motion, 10 mm) across the controller's mu and the
# compliance, in process. Each run takes about 0.3 s of wall time here.
campaign: small
description: the sweep tests' campaign
experiment: ../../experiments/paper-lift.yaml
time_limit_s: 120
set:
  controller.phases.motion_duration_s: 1.0
  controller.motion.amount: 0.01
axes:
  controller.mu: [0.4, 0.6]
  controller.compliance_m_per_n_s: [0.0005, 0.001]
