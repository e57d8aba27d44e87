# Message schedule for handrig-busload: all three fingers on one CAN FD bus (1 Mbit/s arbitration, 5 Mbit/s data), SYNC 1 ms
# Per bus: bit rates [bit/s], SYNC period [ms], and each periodic message: COB-ID, payload
# bytes, classic or FD, BRS, period (period_sync_cycles, or period_ms as a whole multiple of the
# SYNC period), offset_sync_cycles (the cycle within the period it is sent in) and
# frames_per_period. Sporadic frames (EMCY, NMT, F/T tare) are not scheduled load and are left out.
# A tactile scan (every 10th SYNC, 100 Hz) sends one of its 5 frames per SYNC cycle
# (docs/protocol.md, "Tactile scans"), hence one entry per frame with consecutive offsets.
buses:
  - name: hand
    nominal_bitrate: 1000000
    data_bitrate: 5000000
    sync_period_ms: 1.0
    messages:
      - {name: SYNC, id: 0x080, payload_bytes: 1, period_sync_cycles: 1}
      - {name: Heartbeat_master, id: 0x701, payload_bytes: 1, period_ms: 100, offset_sync_cycles: 90}
      # finger 0: joint controller 0x10, F/T sensor 0x20, tactile array 0x30
      - {name: JointCommand_J0,  id: 0x210, payload_bytes: 32, fd: true, brs: true, period_sync_cycles: 1}
      - {name: JointFeedback_J0, id: 0x190, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 1}
      - {name: FtSample_F0,      id: 0x1A0, payload_bytes: 20, fd: true, brs: true, period_sync_cycles: 1}
      - {name: Tactile_T0_frame0, id: 0x1B0, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 0}
      - {name: Tactile_T0_frame1, id: 0x1B0, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 1}
      - {name: Tactile_T0_frame2, id: 0x1B0, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 2}
      - {name: Tactile_T0_frame3, id: 0x1B0, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 3}
      - {name: Tactile_T0_frame4, id: 0x1B0, payload_bytes: 16, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 4}
      - {name: Heartbeat_J0, id: 0x710, payload_bytes: 1, period_ms: 100, offset_sync_cycles: 10}
      - {name: Heartbeat_F0, id: 0x720, payload_bytes: 1, period_ms: 100, offset_sync_cycles: 11}
      - {name: Heartbeat_T0, id: 0x730, payload_bytes: 1, period_ms: 100, offset_sync_cycles: 12}
      # finger 1: joint controller 0x11, F/T sensor 0x21, tactile array 0x31
      - {name: JointCommand_J1,  id: 0x211, payload_bytes: 32, fd: true, brs: true, period_sync_cycles: 1}
      - {name: JointFeedback_J1, id: 0x191, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 1}
      - {name: FtSample_F1,      id: 0x1A1, payload_bytes: 20, fd: true, brs: true, period_sync_cycles: 1}
      - {name: Tactile_T1_frame0, id: 0x1B1, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 5}
      - {name: Tactile_T1_frame1, id: 0x1B1, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 6}
      - {name: Tactile_T1_frame2, id: 0x1B1, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 7}
      - {name: Tactile_T1_frame3, id: 0x1B1, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 8}
      - {name: Tactile_T1_frame4, id: 0x1B1, payload_bytes: 16, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 9}
      - {name: Heartbeat_J1, id: 0x711, payload_bytes: 1, period_ms: 100, offset_sync_cycles: 20}
      - {name: Heartbeat_F1, id: 0x721, payload_bytes: 1, period_ms: 100, offset_sync_cycles: 21}
      - {name: Heartbeat_T1, id: 0x731, payload_bytes: 1, period_ms: 100, offset_sync_cycles: 22}
      # finger 2: joint controller 0x12, F/T sensor 0x22, tactile array 0x32
      - {name: JointCommand_J2,  id: 0x212, payload_bytes: 32, fd: true, brs: true, period_sync_cycles: 1}
      - {name: JointFeedback_J2, id: 0x192, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 1}
      - {name: FtSample_F2,      id: 0x1A2, payload_bytes: 20, fd: true, brs: true, period_sync_cycles: 1}
      - {name: Tactile_T2_frame0, id: 0x1B2, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 0}
      - {name: Tactile_T2_frame1, id: 0x1B2, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 1}
      - {name: Tactile_T2_frame2, id: 0x1B2, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 2}
      - {name: Tactile_T2_frame3, id: 0x1B2, payload_bytes: 64, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 3}
      - {name: Tactile_T2_frame4, id: 0x1B2, payload_bytes: 16, fd: true, brs: true, period_sync_cycles: 10, offset_sync_cycles: 4}
      - {name: Heartbeat_J2, id: 0x712, payload_bytes: 1, period_ms: 100, offset_sync_cycles: 30}
      - {name: Heartbeat_F2, id: 0x722, payload_bytes: 1, period_ms: 100, offset_sync_cycles: 31}
      - {name: Heartbeat_T2, id: 0x732, payload_bytes: 1, period_ms: 100, offset_sync_cycles: 32}
