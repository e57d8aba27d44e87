# rig emulate configuration: the emulated hand holding a sphere (docs/emulator.md
# "Configuration"). Every key is optional; the values here are the defaults unless noted.
time:
  mode: lockstep            # lockstep (one plant step per SYNC) | realtime (the plant follows the clock)
  sync_period_s: 0.001      # the SYNC period, also the plant's step
bus:
  layout: one_bus           # one_bus | bus_per_finger
  interfaces: [vcan0]       # SocketCAN interfaces (1, or 3 for bus_per_finger); --iface overrides
object:
  radius_m: 0.122           # the paper's experiments
  mass_kg: 0.6
  position_m: [0.0, 0.0, 0.56]   # centre in W at power-on, at rest
grasp:
  depth_m: 0.0005           # each fingertip commanded 0.5 mm into the sphere (15 N of contact spring)
  sites:                    # finger f's contact on the sphere [rad] (the paper's equator grasp)
    - {longitude_rad: 2.0943951023931953, latitude_rad: 0.0}
    - {longitude_rad: 0.0, latitude_rad: 0.0}
    - {longitude_rad: -2.0943951023931953, latitude_rad: 0.0}
  # joint_positions_rad: [[...6...], [...6...], [...6...]]   instead of sites
plant:
  substeps: 1               # ODE steps per SYNC
  friction_coefficient: 0.5
  contact_stiffness_n_per_m: 30000
  contact_damping_n_s_per_m: 150
  tactile: true             # sample the tactile arrays (false: all-zero images, faster)
  ft_seed: 1                # F/T noise seeds (finger f: ft_seed + f)
nodes:
  heartbeat_period_s: 0.1
  master_heartbeat_timeout_s: 0.15
  following_error_window_rad: 0.05
  rpdo_timeout_cycles: 3
  tactile_period_cycles: 10
faults:
  seed: 1                   # the frame faults' random stream
  schedule:                 # (not a default: an example) start_s/start_cycle, duration_s/duration_cycles
    - {device: ft1, kind: bias, start_s: 2.0, duration_s: 1.0, force_n: [0.0, 0.0, 0.5]}
    - {device: joint2, kind: late, start_cycle: 4000, duration_cycles: 100, cycles: 2}
