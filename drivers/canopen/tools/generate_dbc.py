#!/usr/bin/python3
"""Writes docs/handrig.dbc, the DBC description of every frame of the handrig protocol.

The DBC is generated because the tactile frames alone have 256 taxel signals and every device
exists once per finger. Where each PDO's signals sit comes from the device dictionaries, as
their EDS files (docs/eds/*.eds, written by handrig-eds from drivers/canopen device_dictionary)
state them in the PDO mapping records 0x1600 / 0x1A00: each mapped object's place in the frame,
in mapping order. This script adds what a mapping does not say: each object's signal names,
scaling, unit and range, the bits inside a status word, the joint command's targets multiplexed
on the mode, and frame 4 of a tactile scan (the multiplexed TPDO's other layout). The codecs
in drivers/canopen/src are checked against the result by canopen_test_dbc. Run:
/usr/bin/python3 drivers/canopen/tools/generate_dbc.py [OUT.dbc [EDS_DIR]] (from the
repository root) and commit the result.
"""
import configparser
import pathlib
import sys

EDS_DIR = pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else "docs/eds")


def pdo_layout(eds_name, mapping_index):
    """[(index, sub, offset_bits, length_bits)] of a PDO, from its mapping record in the EDS."""
    eds = configparser.ConfigParser(interpolation=None, strict=True)
    eds.optionxform = str
    eds.read(EDS_DIR / eds_name, encoding="utf-8")
    record = f"{mapping_index:04X}"
    count = int(eds[f"{record}sub0"]["DefaultValue"], 0)
    layout, offset = [], 0
    for sub in range(1, count + 1):
        entry = int(eds[f"{record}sub{sub:X}"]["DefaultValue"], 0)
        index, sub_index, bits = entry >> 16, (entry >> 8) & 0xFF, entry & 0xFF
        layout.append((index, sub_index, offset, bits))
        offset += bits
    return layout


def place(layout, signals, order=None):
    """The DBC lines of a PDO: signals[(index, sub)] is a list of (inner_offset_bits, make_line)
    for the object at (index, sub); dummy mappings (index 1..7) carry none. An object the
    mapping names without signals here, or signals of an object the mapping lacks, is an
    error: the script and the dictionary must agree."""
    mapped = {(i, s) for i, s, _, _ in layout if not 1 <= i <= 7}
    missing = set(signals) - mapped
    unnamed = mapped - set(signals)
    if missing or unnamed:
        sys.exit(f"generate_dbc.py: the EDS mapping and the signal table disagree: not mapped "
                 f"{sorted(missing)}, without signals {sorted(unnamed)}")
    placed = []
    for index, sub, offset, bits in layout:
        for inner, make in signals.get((index, sub), []):
            placed.append(make(offset + inner))
    if order:
        placed.sort(key=order)
    return [line for _, line in placed]

FINGERS = range(3)
ALL_NODES = ["Master"] + [f"{kind}{f}" for f in FINGERS for kind in ("J", "F", "T")]
SLAVES = ALL_NODES[1:]

messages = []     # (id, name, length, transmitter, [signal lines], fd, cycle_ms, comment)
value_tables = []  # (id, signal, {value: text})


def fmt_factor(x):
    """A factor in plain decimal notation (0.000001, not 1e-06), as DBC editors write it."""
    return f"{x:.10f}".rstrip("0").rstrip(".")


def sig(name, start, length, signed, factor=1, offset=0, lo=0, hi=0, unit="", receivers=("Master",),
        mux=""):
    sign = "-" if signed else "+"
    mux_part = f" {mux}" if mux else ""
    return (f' SG_ {name}{mux_part} : {start}|{length}@1{sign} ({fmt_factor(factor)},{offset:g}) '
            f'[{lo:g}|{hi:g}] "{unit}" {",".join(receivers)}')


# NMT and SYNC: from the master to everybody.
messages.append((0x000, "NMT", 2, "Master", [
    sig("NMT_Command", 0, 8, False, lo=1, hi=130, receivers=SLAVES),
    sig("NMT_TargetNode", 8, 8, False, lo=0, hi=127, receivers=SLAVES),
], False, 0, "NMT command; target node 0 addresses all nodes."))
value_tables.append((0x000, "NMT_Command", {1: "StartRemoteNode", 2: "StopRemoteNode",
                                            128: "EnterPreOperational", 129: "ResetNode",
                                            130: "ResetCommunication"}))
messages.append((0x080, "SYNC", 1, "Master", [
    sig("SYNC_Counter", 0, 8, False, lo=1, hi=240, receivers=SLAVES),
], False, 1, "SYNC with the CiA 301 counter 1..N (N = overflow value <= 240), every 1 ms."))

NMT_STATES = {0: "BootUp", 4: "Stopped", 5: "Operational", 127: "PreOperational"}


def heartbeat(node_id, node):
    msg_id = 0x700 + node_id
    messages.append((msg_id, f"Heartbeat_{node}", 1, node, [
        sig("NMT_State", 0, 8, False, lo=0, hi=127, receivers=["Master"] if node != "Master"
            else SLAVES)], False, 100, "Heartbeat; NMT_State 0 is the boot-up message."))
    value_tables.append((msg_id, "NMT_State", NMT_STATES))


def emcy(node_id, node):
    msg_id = 0x080 + node_id
    lines = [sig("EMCY_ErrorCode", 0, 16, False, lo=0, hi=65535),
             sig("EMCY_ErrorRegister", 16, 8, False, lo=0, hi=255),
             sig("EMCY_Manufacturer0", 24, 8, False, lo=0, hi=255)]
    lines += [sig(f"EMCY_Manufacturer{i}", 24 + 8 * i, 8, False, lo=0, hi=255) for i in range(1, 5)]
    messages.append((msg_id, f"EMCY_{node}", 8, node, lines, False, 0,
                     "Emergency; Manufacturer0 = joint or axis index 0..5, 255 = whole device."))
    value_tables.append((msg_id, "EMCY_ErrorCode", {
        0x0000: "ErrorReset", 0x1000: "Generic", 0x2310: "MotorOvercurrent",
        0x3210: "DcLinkOvervoltage", 0x4210: "DeviceOvertemperature", 0x5000: "DeviceHardware",
        0x6100: "InternalSoftware", 0x8110: "CanOverrun", 0x8120: "CanErrorPassive",
        0x8130: "HeartbeatError", 0x8140: "RecoveredFromBusOff", 0x8210: "PdoLengthError",
        0x8240: "SyncLengthError", 0x8250: "RpdoTimeout", 0x8611: "FollowingError",
        0xFF01: "JointPositionLimit", 0xFF02: "SetpointOutOfRange", 0xFF03: "SyncCycleMissed",
        0xFF10: "ForceTorqueGaugeFault", 0xFF11: "ForceTorqueTareFailed",
        0xFF20: "TactileScanOverrun", 0xFF21: "TactileTaxelFault"}))


heartbeat(0x01, "Master")
for f in FINGERS:
    J, F, T = f"J{f}", f"F{f}", f"T{f}"
    jn, fn, tn = 0x10 + f, 0x20 + f, 0x30 + f

    # Joint controller RPDO1: the targets' unit depends on the mode, so the mode multiplexes:
    # 0x2001 sub j is one field, a position in CSP and a velocity in CSV.
    def target(i):
        return [(0, lambda at, i=i: ((1, i), sig(f"TargetPosition_q{i}", at, 32, True, 0.000001, 0, -10, 10,
                                                 "rad", [J], mux="m8"))),
                (0, lambda at, i=i: ((2, i), sig(f"TargetVelocity_q{i}", at, 32, True, 0.000001, 0, -20, 20,
                                                 "rad/s", [J], mux="m9")))]
    command = {(0x6040, 0): [(0, lambda at: ((0, 0), sig("Controlword", at, 16, False, lo=0, hi=65535,
                                                         receivers=[J])))],
               (0x6060, 0): [(0, lambda at: ((0, 1), sig("ModeOfOperation", at, 8, False, lo=8, hi=9,
                                                         receivers=[J], mux="M")))]}
    for i in range(6):
        command[(0x2001, i + 1)] = target(i)
    lines = place(pdo_layout("joint_controller.eds", 0x1600), command, order=lambda p: p[0])
    messages.append((0x200 + jn, f"JointCommand_{J}", 32, "Master", lines, True, 1,
                     "RPDO1 of the joint controller: CSP (mode 8) positions or CSV (mode 9) "
                     "velocities; bytes 3 and 28..31 reserved, 0."))
    value_tables.append((0x200 + jn, "ModeOfOperation", {8: "CyclicSynchronousPosition",
                                                          9: "CyclicSynchronousVelocity"}))

    def plain(name, bits, signed, factor=1, lo=0, hi=0, unit="", receivers=("Master",), mux=""):
        return [(0, lambda at: ((0, 0), sig(name, at, bits, signed, factor, 0, lo, hi, unit, receivers,
                                            mux=mux)))]
    feedback = {(0x6041, 0): plain("Statusword", 16, False, hi=65535),
                (0x6061, 0): plain("ModeDisplay", 8, True, hi=9),
                (0x2003, 0): plain("SyncCounter", 8, False, hi=240)}
    for i in range(6):
        # CiA 402's multi-axis offset: joint i's objects at index + 0x800 i.
        feedback[(0x6064 + 0x800 * i, 0)] = plain(f"Position_q{i}", 32, True, 0.000001, -10, 10, "rad")
        feedback[(0x606C + 0x800 * i, 0)] = plain(f"Velocity_q{i}", 32, True, 0.000001, -20, 20, "rad/s")
        feedback[(0x2004, i + 1)] = plain(f"FollowingError_q{i}", 16, True, 0.00001, -0.32767, 0.32767, "rad")
    lines = place(pdo_layout("joint_controller.eds", 0x1A00), feedback)
    messages.append((0x180 + jn, f"JointFeedback_{J}", 64, J, lines, True, 1,
                     "TPDO1 of the joint controller, sampled at SYNC; SyncCounter echoes the "
                     "counter of that SYNC (0: it had none)."))
    value_tables.append((0x180 + jn, "ModeDisplay", {0: "None", 8: "CyclicSynchronousPosition",
                                                      9: "CyclicSynchronousVelocity"}))

    # Force/torque sensor.
    sample = {}
    for i, axis in enumerate(("Fx", "Fy", "Fz")):
        sample[(0x2100, i + 1)] = plain(axis, 16, True, 0.001, -32.767, 32.767, "N")
    for i, axis in enumerate(("Tx", "Ty", "Tz")):
        sample[(0x2100, i + 4)] = plain(axis, 16, True, 0.00001, -0.32767, 0.32767, "N*m")
    sample[(0x2101, 0)] = plain("SampleCounter", 16, False, hi=65535)
    # The status word's bits (0x2102): saturated Fx..Tz, tare active, sensor fault.
    status = [(i, lambda at, axis=axis: ((0, 0), sig(f"Saturated_{axis}", at, 1, False, lo=0, hi=1)))
              for i, axis in enumerate(("Fx", "Fy", "Fz", "Tx", "Ty", "Tz"))]
    status.append((8, lambda at: ((0, 0), sig("TareActive", at, 1, False, lo=0, hi=1))))
    status.append((15, lambda at: ((0, 0), sig("SensorFault", at, 1, False, lo=0, hi=1))))
    sample[(0x2102, 0)] = status
    sample[(0x2003, 0)] = plain("SyncCounter", 8, False, hi=240)
    lines = place(pdo_layout("force_torque_sensor.eds", 0x1A00), sample)
    messages.append((0x180 + fn, f"FtSample_{F}", 20, F, lines, True, 1,
                     "TPDO1 of the F/T sensor: wrench on the fingertip in the sensor frame; "
                     "count -32768 reserved; SyncCounter echoes the counter of the SYNC the "
                     "sample was taken at (0: it had none); bytes 17..19 reserved, 0."))
    lines = place(pdo_layout("force_torque_sensor.eds", 0x1600),
                  {(0x2110, 0): plain("FtCommand", 8, False, lo=1, hi=2, receivers=[F])})
    messages.append((0x200 + fn, f"FtCommand_{F}", 1, "Master", lines, False, 0,
                     "RPDO1 of the F/T sensor, sent on demand."))
    value_tables.append((0x200 + fn, "FtCommand", {1: "Tare", 2: "ClearTare"}))

    # Tactile array: 5 frames per scan, multiplexed on FrameIndex. The mapping record is the
    # layout of frames 0..3 (frame index, scan counter, 62 taxel bytes); frame 4 is 16 bytes:
    # its 8 taxels where the others have their first 8, then the status bits (byte 10) and
    # the SYNC counter (byte 12), which no mapping entry can say for one frame of a PDO.
    frame_layout = pdo_layout("tactile_array.eds", 0x1A00)

    def taxel_signals(k):
        """The k-th taxel byte of frame f is taxel 62 f + k (frame 4 has 8 of them)."""
        return [(0, lambda at, k=k, f=f: ((1 + f, k), sig(f"Taxel_{62 * f + k:03d}", at, 8, False, 0.4, 0, 0,
                                                          102, "kPa", mux=f"m{f}")))
                for f in range(5) if f < 4 or k < 8]
    scan = {(0x2202, 0): [(0, lambda at: ((0, 0), sig("FrameIndex", at, 8, False, lo=0, hi=4, mux="M")))],
            (0x2203, 0): [(0, lambda at: ((0, 1), sig("ScanCounter", at, 8, False, lo=0, hi=255)))]}
    for k in range(62):
        scan[(0x2204, k + 1)] = taxel_signals(k)
    lines = place(frame_layout, scan, order=lambda p: p[0])
    # Frame 4's status bits and SYNC counter follow its 8 taxels: at the place of frames 0..3's
    # ninth taxel byte, and two bytes after it.
    after_taxels = next(offset for index, sub, offset, _ in frame_layout if (index, sub) == (0x2204, 9))
    lines.append(sig("TaxelFault", after_taxels, 1, False, lo=0, hi=1, mux="m4"))
    lines.append(sig("ScanOverrun", after_taxels + 1, 1, False, lo=0, hi=1, mux="m4"))
    lines.append(sig("SyncCounter", after_taxels + 16, 8, False, lo=0, hi=240, mux="m4"))
    messages.append((0x180 + tn, f"Tactile_{T}", 64, T, lines, True, 10,
                     "TPDO1 of the tactile array: one scan in 5 frames, one per SYNC from the "
                     "scan's SYNC on; frames 0..3 are 64 bytes, frame 4 is 16 bytes (bytes "
                     "13..15 reserved, 0). SyncCounter (frame 4) is the counter of the SYNC the "
                     "scan was sampled at, 4 SYNCs before frame 4. Taxel k is row k/16, "
                     "column k%16."))

    for node_id, node in ((jn, J), (fn, F), (tn, T)):
        emcy(node_id, node)
        heartbeat(node_id, node)

messages.sort(key=lambda m: m[0])
out = ['VERSION "handrig-protocol-1"', "", "NS_ :", "\tCM_", "\tBA_DEF_", "\tBA_", "\tVAL_",
       "\tBA_DEF_DEF_", "", "BS_:", "", "BU_: " + " ".join(ALL_NODES), "", ""]
for msg_id, name, length, tx, lines, fd, cycle, comment in messages:
    out.append(f"BO_ {msg_id} {name}: {length} {tx}")
    out += lines
    out.append("")
out.append("")
out.append('CM_ "handrig hand protocol: CANopen flavoured (CiA 301 services, CiA 402 drive), '
           'see docs/protocol.md. Generated by drivers/canopen/tools/generate_dbc.py.";')
for msg_id, name, length, tx, lines, fd, cycle, comment in messages:
    out.append(f'CM_ BO_ {msg_id} "{comment}";')
out += [
    'BA_DEF_ BO_ "VFrameFormat" ENUM "StandardCAN","ExtendedCAN","reserved","J1939PG",'
    '"reserved","reserved","reserved","reserved","reserved","reserved","reserved","reserved",'
    '"reserved","reserved","StandardCAN_FD","ExtendedCAN_FD";',
    'BA_DEF_ BO_ "CANFD_BRS" ENUM "0","1";',
    'BA_DEF_ BO_ "GenMsgCycleTime" INT 0 65535;',
    'BA_DEF_ "BusType" STRING ;',
    'BA_DEF_DEF_ "VFrameFormat" "StandardCAN";',
    'BA_DEF_DEF_ "CANFD_BRS" "0";',
    'BA_DEF_DEF_ "GenMsgCycleTime" 0;',
    'BA_DEF_DEF_ "BusType" "CAN FD";',
    'BA_ "BusType" "CAN FD";',
]
for msg_id, name, length, tx, lines, fd, cycle, comment in messages:
    if fd:
        out.append(f'BA_ "VFrameFormat" BO_ {msg_id} 14;')
        out.append(f'BA_ "CANFD_BRS" BO_ {msg_id} 1;')
    if cycle:
        out.append(f'BA_ "GenMsgCycleTime" BO_ {msg_id} {cycle};')
for msg_id, signal, table in sorted(value_tables):
    pairs = " ".join(f'{v} "{t}"' for v, t in sorted(table.items(), reverse=True))
    out.append(f"VAL_ {msg_id} {signal} {pairs} ;")

target = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "docs/handrig.dbc")
target.write_text("\n".join(out) + "\n")
print(f"wrote {target}: {len(messages)} messages")
