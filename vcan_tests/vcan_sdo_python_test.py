#!/usr/bin/python3
"""SDO on the emulated hand with an independent client: python-can raw frames only (run under
rig/bus/with_can_bus.sh, which names the interface in HANDRIG_VCAN_IFACE).

usage: vcan_sdo_python_test.py RIG EDS_DIR

Starts `rig emulate` (lockstep, all nine devices on one bus) and, as a CiA 301 SDO client written
here from the standard's frame layouts (not the project's client), checks on its devices:
  * identity 0x1018:1..4 and device type 0x1000 of each of the nine devices, the PDO
    communication and mapping records 0x1400/0x1600/0x1800/0x1A00, and the power-on value of
    every parameter (readable, not PDO-mappable), against the committed EDS files, read here
    with configparser;
  * expedited upload and download; segmented upload (0x1008 device name, 0x1009, 0x100A) with the
    toggles, the size indicated and the last-segment bit; segmented download (with and without
    the size indicated) of a 4-byte value, which CiA 301 lets a client choose for any size;
  * every abort code the server gives, each provoked on a real device: 0x06020000, 0x06090011,
    0x06010002, 0x06010001, 0x06070012, 0x06070013, 0x06090031, 0x06090032, 0x06090030,
    0x05030000, 0x05040001, 0x05040000 (a segmented upload left waiting while SYNCs move the
    lockstep emulator's clock 1 s, exactly at the 1000th SYNC of 1 ms), 0x08000022;
  * that the heartbeat times written by SDO act on the bus (heartbeats counted over 950 SYNCs),
    and that no device sent an EMCY: every refusal was an SDO abort and nothing else.
Nothing is paced by sleeps: each request waits for its answer (bus.recv with a guard of 10 s),
and the emulator's readiness is its nine boot-up messages.
"""
import configparser
import os
import signal
import struct
import subprocess
import sys
import tempfile

import can

RIG, EDS_DIR = sys.argv[1:3]
IFACE = os.environ.get("HANDRIG_VCAN_IFACE", "")
GUARD_S = 10.0
JOINTS, FORCE_TORQUE, TACTILE = (0x10, 0x11, 0x12), (0x20, 0x21, 0x22), (0x30, 0x31, 0x32)
NODES = JOINTS + FORCE_TORQUE + TACTILE
EDS_OF = {**{n: "joint_controller.eds" for n in JOINTS}, **{n: "force_torque_sensor.eds" for n in FORCE_TORQUE},
          **{n: "tactile_array.eds" for n in TACTILE}}
# CiA 301 abort codes.
OBJECT_DOES_NOT_EXIST = 0x06020000
SUB_INDEX_DOES_NOT_EXIST = 0x06090011
WRITE_OF_READ_ONLY = 0x06010002
READ_OF_WRITE_ONLY = 0x06010001
LENGTH_TOO_HIGH = 0x06070012
LENGTH_TOO_LOW = 0x06070013
VALUE_TOO_HIGH = 0x06090031
VALUE_TOO_LOW = 0x06090032
VALUE_RANGE_EXCEEDED = 0x06090030
TOGGLE_NOT_ALTERNATED = 0x05030000
COMMAND_SPECIFIER_NOT_VALID = 0x05040001
TIMED_OUT = 0x05040000
DEVICE_STATE = 0x08000022
# CiA 301 static data types in an EDS: size in bytes and signedness.
SIZES = {0x0002: (1, True), 0x0003: (2, True), 0x0004: (4, True), 0x0005: (1, False), 0x0006: (2, False),
         0x0007: (4, False)}

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message, flush=True)
    return condition


class Aborted(Exception):
    def __init__(self, code, index, sub):
        super().__init__(f"SDO abort 0x{code:08X} for 0x{index:04X}:{sub}")
        self.code, self.index, self.sub = code, index, sub


class SdoClient:
    """A CiA 301 SDO client over raw frames: request 0x600 + node, answer 0x580 + node."""

    def __init__(self, bus):
        self.bus = bus
        self.others = []  # frames seen while waiting for an answer (heartbeats, TPDOs)
        self.emergencies = []  # EMCY frames (0x080 + node) seen at any time

    def send(self, node, data):
        data = bytes(data) + bytes(8 - len(data))
        self.bus.send(can.Message(arbitration_id=0x600 + node, is_extended_id=False, data=data))

    def answer(self, node):
        """The next SDO answer of `node` (other frames are kept in self.others)."""
        while True:
            message = self.bus.recv(timeout=GUARD_S)
            if message is None:
                raise TimeoutError(f"no SDO answer from node 0x{node:02X} within {GUARD_S} s")
            if message.is_error_frame:
                continue
            if 0x080 < message.arbitration_id < 0x100:
                self.emergencies.append(message)
            if message.arbitration_id == 0x580 + node:
                check(len(message.data) == 8 and not message.is_fd,
                      f"node 0x{node:02X}: SDO answer of {len(message.data)} bytes, fd {message.is_fd}")
                return bytes(message.data)
            self.others.append(message)

    def exchange(self, node, data):
        self.send(node, data)
        return self.answer(node)

    @staticmethod
    def raise_if_abort(answer):
        if answer[0] == 0x80:
            index, sub, code = struct.unpack_from("<HBI", answer, 1)
            raise Aborted(code, index, sub)

    def upload(self, node, index, sub, wrong_toggle_at=None):
        """Bytes of the entry: expedited or segmented, whichever the server chooses."""
        a = self.exchange(node, struct.pack("<BHB", 0x40, index, sub))
        self.raise_if_abort(a)
        check(a[0] & 0xE0 == 0x40, f"0x{node:02X} 0x{index:04X}:{sub}: not an initiate upload answer: {a.hex()}")
        check(struct.unpack_from("<HB", a, 1) == (index, sub), f"0x{node:02X}: answer names another entry: {a.hex()}")
        if a[0] & 0x02:  # e: expedited
            size = 4 - ((a[0] >> 2) & 3) if a[0] & 0x01 else 4
            return a[4:4 + size]
        check(a[0] & 0x01, f"0x{node:02X} 0x{index:04X}:{sub}: segmented without size")
        size = struct.unpack_from("<I", a, 4)[0]
        data, toggle, segment = b"", 0, 0
        while True:
            sent_toggle = toggle ^ 0x10 if segment == wrong_toggle_at else toggle
            s = self.exchange(node, [0x60 | sent_toggle])
            self.raise_if_abort(s)
            check(s[0] & 0xE0 == 0x00, f"0x{node:02X}: not an upload segment: {s.hex()}")
            check(s[0] & 0x10 == toggle, f"0x{node:02X}: segment {segment} toggle {s[0] & 0x10:#x}, expected {toggle:#x}")
            data += s[1:8 - ((s[0] >> 1) & 7)]
            if s[0] & 0x01:  # c: no more segments
                break
            toggle ^= 0x10
            segment += 1
            check(segment < 64, "segmented upload does not end")
        check(len(data) == size, f"0x{node:02X} 0x{index:04X}:{sub}: {len(data)} bytes, {size} announced")
        return data

    def read(self, node, index, sub, data_type):
        size, signed = SIZES[data_type]
        raw = self.upload(node, index, sub)
        check(len(raw) == size, f"0x{node:02X} 0x{index:04X}:{sub}: {len(raw)} bytes for type 0x{data_type:04X}")
        return int.from_bytes(raw, "little", signed=signed)

    def download(self, node, index, sub, value, size):
        """Expedited with the size indicated: 0x23 | (4 - size) << 2."""
        data = (value & ((1 << (8 * size)) - 1)).to_bytes(size, "little")
        a = self.exchange(node, struct.pack("<BHB", 0x23 | ((4 - size) << 2), index, sub) + data.ljust(4, b"\0"))
        self.raise_if_abort(a)
        check(a[0] == 0x60 and struct.unpack_from("<HB", a, 1) == (index, sub),
              f"0x{node:02X} 0x{index:04X}:{sub}: download not confirmed: {a.hex()}")

    def download_segmented(self, node, index, sub, data, size_indicated=True, wrong_toggle_at=None):
        initiate = struct.pack("<BHBI", 0x21 if size_indicated else 0x20, index, sub, len(data) if size_indicated else 0)
        a = self.exchange(node, initiate)
        self.raise_if_abort(a)
        check(a[0] == 0x60 and struct.unpack_from("<HB", a, 1) == (index, sub),
              f"0x{node:02X} 0x{index:04X}:{sub}: segmented initiate not confirmed: {a.hex()}")
        toggle = 0
        chunks = [data[i:i + 7] for i in range(0, len(data), 7)] or [b""]
        for i, chunk in enumerate(chunks):
            last = i == len(chunks) - 1
            sent_toggle = toggle ^ 0x10 if i == wrong_toggle_at else toggle
            s = self.exchange(node, bytes([sent_toggle | ((7 - len(chunk)) << 1) | int(last)]) + chunk.ljust(7, b"\0"))
            self.raise_if_abort(s)
            check(s[0] == 0x20 | toggle, f"0x{node:02X}: download segment {i} answered {s.hex()}")
            toggle ^= 0x10

    def expect_abort(self, code, what, function, *args, **kwargs):
        try:
            function(*args, **kwargs)
        except Aborted as abort:
            check(abort.code == code, f"{what}: abort 0x{abort.code:08X}, expected 0x{code:08X}")
            return abort
        check(False, f"{what}: no abort, expected 0x{code:08X}")
        return None


def load_eds(name):
    eds = configparser.ConfigParser(interpolation=None, strict=True)
    eds.optionxform = str
    with open(os.path.join(EDS_DIR, name), encoding="ascii") as f:
        eds.read_file(f)
    return eds


def entry_sections(eds):
    """(index, sub, section) of every entry: a VAR's [XXXX] as sub 0, each [XXXXsubN]."""
    out = []
    for s in eds.sections():
        if len(s) == 4 and all(c in "0123456789ABCDEFabcdef" for c in s):
            if int(eds[s].get("ObjectType", "0x7"), 0) == 0x7:
                out.append((int(s, 16), 0, eds[s]))
        elif len(s) > 7 and s[4:7].lower() == "sub":
            out.append((int(s[:4], 16), int(s[7:], 16), eds[s]))
    return sorted(out, key=lambda e: (e[0], e[1]))


def default_of(section, node):
    text = section["DefaultValue"]
    if text.upper().startswith("$NODEID+"):
        return node + int(text[8:], 0)
    return int(text, 0)


def section_of(eds, index, sub):
    name = f"{index:04X}" if eds.has_section(f"{index:04X}") and not eds.has_section(f"{index:04X}sub0") \
        else f"{index:04X}sub{sub:X}"
    return eds[name] if eds.has_section(name) else None


def wait_for_boot_ups(bus):
    """The emulator is ready when all nine devices have sent their boot-up message (its set-up,
    the plant and the grasp, takes seconds under User-Mode Linux: a longer guard)."""
    seen = set()
    while seen != set(NODES):
        message = bus.recv(timeout=60.0)
        if message is None:
            check(False, f"boot-up missing from {sorted(set(NODES) - seen)}")
            return False
        if 0x700 < message.arbitration_id < 0x780 and bytes(message.data) == b"\x00":
            seen.add(message.arbitration_id - 0x700)
    return True


def nmt(bus, command, node):
    bus.send(can.Message(arbitration_id=0x000, is_extended_id=False, data=[command, node]))


def identity_and_records(sdo, eds_files):
    """0x1000, 0x1018 and the PDO records of each device as its EDS has them."""
    for node in NODES:
        eds = eds_files[EDS_OF[node]]
        info = eds["DeviceInfo"]
        what = f"node 0x{node:02X} ({EDS_OF[node]})"
        check(sdo.read(node, 0x1000, 0, 0x0007) == int(eds["1000"]["DefaultValue"], 0), f"{what}: 0x1000")
        check(sdo.read(node, 0x1018, 0, 0x0005) == int(eds["1018sub0"]["DefaultValue"], 0), f"{what}: 0x1018:0")
        for sub, key in ((1, "VendorNumber"), (2, "ProductNumber"), (3, "RevisionNumber")):
            value = sdo.read(node, 0x1018, sub, 0x0007)
            check(value == int(info[key], 0) == int(eds[f"1018sub{sub}"]["DefaultValue"], 0),
                  f"{what}: 0x1018:{sub} = 0x{value:X}, EDS {key} {info[key]}")
        # The serial number is the device's own (drivers/nodes NodeConfig: the node id by default).
        check(sdo.read(node, 0x1018, 4, 0x0007) == node, f"{what}: serial number")
        records = [0x1800, 0x1A00] + ([0x1400, 0x1600] if int(info["NrOfRXPDO"], 0) else [])
        check(int(info["NrOfTXPDO"], 0) == 1, f"{what}: NrOfTXPDO")
        for index in records:
            subs = sorted(sub for i, sub, _ in entry_sections(eds) if i == index)
            check(len(subs) == int(eds[f"{index:04X}"]["SubNumber"], 0), f"{what}: 0x{index:04X} SubNumber")
            for sub in subs:
                section = eds[f"{index:04X}sub{sub:X}"]
                value = sdo.read(node, index, sub, int(section["DataType"], 0))
                check(value == default_of(section, node),
                      f"{what}: 0x{index:04X}:{sub} = 0x{value:X}, EDS {section['DefaultValue']}")
            # A sub-index the EDS does not list is one the device does not have.
            for sub in range(max(subs) + 2):
                if sub not in subs:
                    sdo.expect_abort(SUB_INDEX_DOES_NOT_EXIST, f"{what}: 0x{index:04X}:{sub}",
                                     sdo.upload, node, index, sub)
        if not int(info["NrOfRXPDO"], 0):
            sdo.expect_abort(OBJECT_DOES_NOT_EXIST, f"{what}: 0x1400 without RPDO", sdo.upload, node, 0x1400, 1)
        # The mapping's first entry is a TPDO object the EDS lists as mappable.
        first = int(eds["1A00sub1"]["DefaultValue"], 0)
        mapped = section_of(eds, first >> 16, (first >> 8) & 0xFF)
        check(mapped is not None and mapped["PDOMapping"] == "1", f"{what}: 0x1A00:1 maps 0x{first:08X}")


def power_on_values(sdo, eds_files):
    """Every readable parameter (not PDO-mappable: process data moves with the plant) reads its EDS
    DefaultValue at power-on; strings are read by segmented upload. The emulator's configuration
    is its defaults (docs/emulator.md), the EDS's power-on values."""
    for node in NODES:
        eds = eds_files[EDS_OF[node]]
        count = 0
        for index, sub, section in entry_sections(eds):
            if section["PDOMapping"] == "1" or section["AccessType"] == "wo" or (index, sub) == (0x1018, 4):
                continue
            data_type = int(section["DataType"], 0)
            what = f"node 0x{node:02X} 0x{index:04X}:{sub} ({section['ParameterName']})"
            if data_type == 0x0009:
                text = sdo.upload(node, index, sub).decode("ascii")
                check(text == section["DefaultValue"], f"{what}: '{text}', EDS '{section['DefaultValue']}'")
            else:
                value = sdo.read(node, index, sub, data_type)
                check(value == default_of(section, node), f"{what}: {value}, EDS DefaultValue {section['DefaultValue']}")
            count += 1
        print(f"node 0x{node:02X}: {count} parameters compared with their EDS defaults", flush=True)


def transfers(sdo, eds_files):
    ft = eds_files["force_torque_sensor.eds"]
    # Expedited downloads of 1, 2 and 4 bytes, read back by expedited upload.
    sdo.download(0x20, 0x2112, 0, 4, 1)
    check(sdo.read(0x20, 0x2112, 0, 0x0005) == 4, "0x20 0x2112 filter length after writing 4")
    sdo.download(0x20, 0x1017, 0, 50, 2)
    check(sdo.read(0x20, 0x1017, 0, 0x0006) == 50, "0x20 0x1017 after writing 50 ms")
    sdo.download(0x20, 0x2113, 1, 1_500_000, 4)
    check(sdo.read(0x20, 0x2113, 1, 0x0004) == 1_500_000, "0x20 0x2113:1 after writing 1.5")
    check(sdo.read(0x21, 0x2113, 1, 0x0004) == int(ft["2113sub1"]["DefaultValue"], 0), "0x21 unchanged by 0x20's write")
    # Segmented uploads: the device name (more than 4 bytes: the server must segment it).
    for node in (0x10, 0x21, 0x32):
        eds = eds_files[EDS_OF[node]]
        for index in (0x1008, 0x1009, 0x100A):
            text = eds[f"{index:04X}"]["DefaultValue"]
            check(len(text) > 4, f"0x{index:04X} '{text}' would go expedited")
            got = sdo.upload(node, index, 0).decode("ascii")
            check(got == text, f"0x{node:02X} 0x{index:04X}: '{got}', EDS '{text}'")
    # Segmented downloads. No writable entry is longer than 4 bytes (the EDS's only longer ones,
    # the strings, are const), and CiA 301 lets the client choose a segmented transfer for any
    # size: a 4-byte gain in one segment, with the size indicated and without it.
    writable_long = [(i, s) for i, s, sec in entry_sections(ft) + entry_sections(eds_files["joint_controller.eds"])
                     if sec["AccessType"] in ("rw", "wo") and int(sec["DataType"], 0) not in SIZES]
    check(not writable_long, f"writable entries longer than 4 bytes: {writable_long}")
    sdo.download_segmented(0x21, 0x2113, 2, struct.pack("<i", 1_234_567))
    check(sdo.read(0x21, 0x2113, 2, 0x0004) == 1_234_567, "0x21 0x2113:2 after a segmented download")
    sdo.download_segmented(0x21, 0x2113, 3, struct.pack("<i", 654_321), size_indicated=False)
    check(sdo.read(0x21, 0x2113, 3, 0x0004) == 654_321, "0x21 0x2113:3 after a segmented download without size")
    # Two bytes to the u16 heartbeat time, segmented.
    sdo.download_segmented(0x11, 0x1017, 0, struct.pack("<H", 250))
    check(sdo.read(0x11, 0x1017, 0, 0x0006) == 250, "0x11 0x1017 after a segmented download")


def aborts(sdo, bus, eds_files):
    joint, ft, tactile = (eds_files[n] for n in ("joint_controller.eds", "force_torque_sensor.eds", "tactile_array.eds"))
    check(not joint.has_section("3000"), "0x3000 in the EDS")
    a = sdo.expect_abort(OBJECT_DOES_NOT_EXIST, "upload 0x3000", sdo.upload, 0x10, 0x3000, 0)
    check(a is None or (a.index, a.sub) == (0x3000, 0), "the abort names 0x3000:0")
    sdo.expect_abort(OBJECT_DOES_NOT_EXIST, "download 0x3000", sdo.download, 0x22, 0x3000, 0, 1, 1)
    check(int(joint["1018"]["SubNumber"], 0) == 5, "0x1018 SubNumber")
    sdo.expect_abort(SUB_INDEX_DOES_NOT_EXIST, "upload 0x1018:9", sdo.upload, 0x10, 0x1018, 9)
    check(joint["1018sub1"]["AccessType"] == "ro", "0x1018:1 ro in the EDS")
    sdo.expect_abort(WRITE_OF_READ_ONLY, "download 0x1018:1", sdo.download, 0x10, 0x1018, 1, 7, 4)
    sdo.expect_abort(WRITE_OF_READ_ONLY, "download const 0x1000", sdo.download, 0x30, 0x1000, 0, 0, 4)
    check(ft["2110"]["AccessType"] == "wo", "0x2110 wo in the EDS")
    sdo.expect_abort(READ_OF_WRITE_ONLY, "upload 0x2110 (tare command)", sdo.upload, 0x21, 0x2110, 0)
    check(int(joint["1017"]["DataType"], 0) == 0x0006, "0x1017 UNSIGNED16 in the EDS")
    sdo.expect_abort(LENGTH_TOO_HIGH, "4 bytes to the u16 0x1017", sdo.download, 0x12, 0x1017, 0, 100, 4)
    sdo.expect_abort(LENGTH_TOO_LOW, "1 byte to the u16 0x1017", sdo.download, 0x12, 0x1017, 0, 100, 1)
    sdo.expect_abort(LENGTH_TOO_HIGH, "segmented 8 bytes to the i32 0x2113:1", sdo.download_segmented,
                     0x22, 0x2113, 1, bytes(8))
    # The EDS's limits are the ones the device enforces.
    high = int(ft["2113sub1"]["HighLimit"], 0)
    low = int(ft["2113sub1"]["LowLimit"], 0)
    sdo.expect_abort(VALUE_TOO_HIGH, "0x2113:1 above HighLimit", sdo.download, 0x22, 0x2113, 1, high + 1, 4)
    sdo.expect_abort(VALUE_TOO_LOW, "0x2113:1 below LowLimit", sdo.download, 0x22, 0x2113, 1, low - 1, 4)
    sdo.download(0x22, 0x2113, 1, high, 4)  # the limits themselves are accepted
    sdo.download(0x22, 0x2113, 1, low, 4)
    check(int(joint["1017"]["LowLimit"], 0) == 1, "0x1017 LowLimit")
    sdo.expect_abort(VALUE_TOO_LOW, "0x1017 = 0", sdo.download, 0x12, 0x1017, 0, 0, 2)
    sdo.expect_abort(VALUE_TOO_HIGH, "0x2200 above HighLimit", sdo.download, 0x31, 0x2200, 0,
                     int(tactile["2200"]["HighLimit"], 0) + 1, 2)
    # 0x1003:0: only 0 may be written (CiA 301), 1 is inside the entry's range.
    check(int(joint["1003sub0"].get("HighLimit", "0x8"), 0) >= 1, "0x1003:0 HighLimit")
    sdo.expect_abort(VALUE_RANGE_EXCEEDED, "0x1003:0 = 1", sdo.download, 0x10, 0x1003, 0, 1, 1)
    sdo.download(0x10, 0x1003, 0, 0, 1)
    # Toggle bit not alternated: the second segment request of an upload repeats the first toggle.
    sdo.expect_abort(TOGGLE_NOT_ALTERNATED, "upload 0x1008 with a repeated toggle", sdo.upload, 0x11, 0x1008, 0,
                     wrong_toggle_at=1)
    sdo.expect_abort(TOGGLE_NOT_ALTERNATED, "download segment with toggle 1 first", sdo.download_segmented,
                     0x20, 0x2113, 4, struct.pack("<i", 1_000_000), wrong_toggle_at=0)
    check(sdo.upload(0x11, 0x1008, 0).decode() == joint["1008"]["DefaultValue"], "0x11 served again after the abort")
    # Command specifier not valid: ccs 7; an upload segment with no transfer in progress; a block
    # upload (ccs 5, not served); a new initiate in the middle of a segmented upload.
    a = sdo.exchange(0x12, struct.pack("<BHB", 0xE0, 0x1000, 0))
    check(a[0] == 0x80 and struct.unpack_from("<I", a, 4)[0] == COMMAND_SPECIFIER_NOT_VALID, f"ccs 7: {a.hex()}")
    a = sdo.exchange(0x12, [0x60])
    check(a[0] == 0x80 and struct.unpack_from("<I", a, 4)[0] == COMMAND_SPECIFIER_NOT_VALID, f"lone segment: {a.hex()}")
    a = sdo.exchange(0x12, struct.pack("<BHBB", 0xA0, 0x1008, 0, 0x7F))
    check(a[0] == 0x80 and struct.unpack_from("<I", a, 4)[0] == COMMAND_SPECIFIER_NOT_VALID, f"block upload: {a.hex()}")
    a = sdo.exchange(0x12, struct.pack("<BHB", 0x40, 0x1008, 0))
    check(a[0] == 0x41, f"0x1008 initiate: {a.hex()}")
    a = sdo.exchange(0x12, struct.pack("<BHB", 0x40, 0x1000, 0))
    check(a[0] == 0x80 and struct.unpack_from("<HBI", a, 1) == (0x1008, 0, COMMAND_SPECIFIER_NOT_VALID),
          f"initiate during a segmented upload: {a.hex()}")
    check(sdo.read(0x12, 0x1000, 0, 0x0007) == int(joint["1000"]["DefaultValue"], 0), "0x12 served after the abort")
    # Data not transferable in the present device state: the scan period while operational (and
    # the SYNC counter overflow, CiA 301); both accepted again in pre-operational.
    nmt(bus, 0x01, 0x30)
    nmt(bus, 0x01, 0x10)
    sdo.expect_abort(DEVICE_STATE, "0x2200 while operational", sdo.download, 0x30, 0x2200, 0, 20, 2)
    sdo.expect_abort(DEVICE_STATE, "0x1019 while operational", sdo.download, 0x10, 0x1019, 0, 100, 1)
    nmt(bus, 0x80, 0x30)
    nmt(bus, 0x80, 0x10)
    sdo.download(0x30, 0x2200, 0, 20, 2)
    check(sdo.read(0x30, 0x2200, 0, 0x0006) == 20, "0x2200 written in pre-operational")
    sdo.download(0x10, 0x1019, 0, 100, 1)
    check(sdo.read(0x10, 0x1019, 0, 0x0005) == 100, "0x1019 written in pre-operational")


def sdo_timeout(sdo, bus):
    """A segmented upload left waiting is aborted after 1 s of the emulator's time. In lockstep that
    time moves with the SYNCs only (HandEmulator::lockstep_time: cycle k at k SYNC periods of 1 ms),
    so the client sends SYNCs, 50 at a time, each batch followed by an SDO request to another
    device whose answer says the batch has been handled (one socket, frames in order)."""
    a = sdo.exchange(0x22, struct.pack("<BHB", 0x40, 0x1008, 0))
    check(a[0] == 0x41, f"0x22 0x1008 initiate: {a.hex()}")
    counter, sent = 0, 0

    def syncs(n):
        nonlocal counter, sent
        for _ in range(n):
            counter = counter % 240 + 1
            bus.send(can.Message(arbitration_id=0x080, is_extended_id=False, data=[counter]))
            sent += 1

    def aborts_seen():
        return [m for m in sdo.others if m.arbitration_id == 0x5A2]

    sdo.others.clear()
    while sent < 999:
        syncs(min(50, 999 - sent))
        sdo.read(0x20, 0x1000, 0, 0x0007)  # the batch is handled
        if not check(not aborts_seen(), f"SDO abort from 0x22 after {sent} SYNCs, before 1 s"):
            return
        if sent == 950:
            # The heartbeat times written by SDO in transfers() act on the bus (CiA 301: one
            # heartbeat every 0x1017 ms; here 1 ms a SYNC). Each device's first heartbeat was
            # scheduled at boot-up, 100 ms (its power-on 0x1017) after its boot-up message at
            # time 0; then the period written: 0x20 50 ms (100, 150, ..., 950: 18 heartbeats by
            # SYNC 950), 0x11 250 ms (100, 350, 600, 850: 4), 0x21 unchanged (100, ..., 900: 9).
            beats = {n: sum(1 for m in sdo.others if m.arbitration_id == 0x700 + n and bytes(m.data) == b"\x7f")
                     for n in (0x20, 0x11, 0x21)}
            check(beats == {0x20: 18, 0x11: 4, 0x21: 9}, f"heartbeats in 950 SYNCs after the 0x1017 writes: {beats}")
    syncs(1)  # the 1000th: 1 s since the initiate
    a = sdo.answer(0x22)
    check(a[0] == 0x80 and struct.unpack_from("<HBI", a, 1) == (0x1008, 0, TIMED_OUT), f"timeout abort: {a.hex()}")
    print(f"0x22: SDO timeout abort at SYNC {sent} after the initiate", flush=True)
    # The server is idle again: a new transfer is served.
    check(sdo.upload(0x22, 0x1008, 0).decode().startswith("handrig"), "0x22 served after the timeout")


def main():
    if not check(bool(IFACE), "HANDRIG_VCAN_IFACE not set (run under rig/bus/with_can_bus.sh)"):
        return 1
    eds_files = {name: load_eds(name) for name in set(EDS_OF.values())}
    with tempfile.TemporaryDirectory() as tmp:
        config = os.path.join(tmp, "hand.yaml")
        with open(config, "w", encoding="utf-8") as f:
            f.write("time: {mode: lockstep, sync_period_s: 0.001}\n"
                    f"bus: {{layout: one_bus, interfaces: [{IFACE}]}}\n"
                    "plant: {tactile: false}\n")
        # Bound before the emulator starts, so that no boot-up message is missed.
        with can.Bus(interface="socketcan", channel=IFACE, fd=True) as bus:
            emulator = subprocess.Popen([RIG, "emulate", config, "--iface", IFACE, "--lockstep"],
                                        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                        stderr=subprocess.STDOUT, text=True)
            try:
                if wait_for_boot_ups(bus):
                    sdo = SdoClient(bus)
                    steps = (("identity and PDO records", identity_and_records, (sdo, eds_files)),
                             ("power-on values", power_on_values, (sdo, eds_files)),
                             ("transfers", transfers, (sdo, eds_files)),
                             ("aborts", aborts, (sdo, bus, eds_files)),
                             ("SDO timeout", sdo_timeout, (sdo, bus)))
                    for name, step, args in steps:
                        before = len(failures)
                        try:
                            step(*args)
                        except (Aborted, TimeoutError) as error:
                            check(False, f"{name}: {error}")
                        print(f"{name}: {'ok' if len(failures) == before else 'FAILED'}", flush=True)
                    # No device reported an error: every refusal above was an SDO abort only.
                    check(not sdo.emergencies, "EMCY frames: " + ", ".join(
                        f"{m.arbitration_id:03X}#{bytes(m.data).hex()}" for m in sdo.emergencies))
            finally:
                emulator.send_signal(signal.SIGTERM)
                output, _ = emulator.communicate(timeout=60)
                print(output, end="", flush=True)
        check(emulator.returncode == 0, f"rig emulate exit status {emulator.returncode}")
    print("FAILED" if failures else "OK", f"({len(failures)} failures)", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
