# sweep_bus_test's campaign: two short lifts on the bus, each on a bus of its own (rig run
# without --iface: rig/bus/with_can_bus.sh, User-Mode Linux here), at once on two workers.
campaign: bus
description: two short lifts on the bus
experiment: ../../experiments/paper-lift.yaml
mode: bus
time_limit_s: 600
set:
  controller.phases.motion_duration_s: 1.0
  controller.motion.amount: 0.01
axes:
  controller.mu: [0.4, 0.5]
