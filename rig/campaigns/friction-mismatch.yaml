# Model mismatch, friction: the mu the optimizer assumes against the skin's real one, 0.2 to 1.0
# each, in the paper's lift. Where the controller assumes more friction than there is, the forces
# it asks for lie outside the real cone and the object slips.
#   rig sweep rig/campaigns/friction-mismatch.yaml && rig report campaigns/friction-mismatch
campaign: friction-mismatch
description: >
  The controller's mu against the plant's (0.2 to 1.0 each) in the paper's lift.
experiment: ../experiments/paper-lift.yaml
mode: in-process
time_limit_s: 300
axes:
  controller.mu: {from: 0.2, to: 1.0, step: 0.2}
  plant.mu: {from: 0.2, to: 1.0, step: 0.2}
