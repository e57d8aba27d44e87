#!/usr/bin/python3
"""Brings a handrig joint controller node up with python-can alone, as an independent CAN
master: waits for the node's boot-up message, sends NMT start, three SYNCs (with a CiA 402
"shutdown" RPDO after the first), decodes each TPDO1 with struct, and stops the node.

    python_can_node_bringup.py IFACE NODE_ID

Prints one line per step (bootup, then "sync K ..." per SYNC). Layouts: docs/protocol.md.
Needs Debian's python3-can (/usr/bin/python3).
"""
import struct
import sys

import can

TIMEOUT_S = 10.0


def receive(bus, arbitration_id):
    """The next frame with this id (others, e.g. heartbeats, are skipped)."""
    while True:
        message = bus.recv(timeout=TIMEOUT_S)
        if message is None:
            raise TimeoutError(f"no frame 0x{arbitration_id:03X} within {TIMEOUT_S} s")
        if message.arbitration_id == arbitration_id and not message.is_error_frame:
            return message


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    iface, node = sys.argv[1], int(sys.argv[2], 0)
    with can.Bus(interface="socketcan", channel=iface, fd=True) as bus:
        boot_up = receive(bus, 0x700 + node)
        print(f"bootup len {len(boot_up.data)} state 0x{boot_up.data[0]:02x}", flush=True)
        bus.send(can.Message(arbitration_id=0x000, is_extended_id=False, data=[0x01, node]))
        for counter in (1, 2, 3):
            bus.send(can.Message(arbitration_id=0x080, is_extended_id=False, data=[counter]))
            feedback = receive(bus, 0x180 + node)
            # Byte 3 echoes the counter of the SYNC the feedback answers.
            statusword, mode, sync_counter = struct.unpack_from("<HbB", feedback.data, 0)
            positions = struct.unpack_from("<6i", feedback.data, 4)
            errors = struct.unpack_from("<6h", feedback.data, 52)
            print(f"sync {counter} fd {int(feedback.is_fd)} brs {int(feedback.bitrate_switch)} "
                  f"len {len(feedback.data)} statusword 0x{statusword:04x} mode {mode} "
                  f"sync_counter {sync_counter} "
                  f"position0_urad {positions[0]} position5_urad {positions[5]} "
                  f"following_error0_10urad {errors[0]}", flush=True)
            if counter == 1:
                # JointCommand: controlword 0x0006 (shutdown), mode 8 (CSP), 6 targets, 32 bytes.
                command = struct.pack("<Hbx6i4x", 0x0006, 8, *([0] * 6))
                bus.send(can.Message(arbitration_id=0x200 + node, is_extended_id=False, is_fd=True,
                                     bitrate_switch=True, data=command))
        bus.send(can.Message(arbitration_id=0x000, is_extended_id=False, data=[0x02, node]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
