#!/usr/bin/python3
"""`rig sdo`, `rig nmt` and `rig scan` on a real SocketCAN bus, in one boot of with_can_bus.sh.

usage: vcan_canopen_tools_test.py RIG TEST_SERVER

TEST_SERVER (vcan_canopen_test_server.cpp) serves SDO for nodes 0x10 and 0x11 on the bus and
answers NMT with heartbeats; it prints "ready" when it listens and "wrote NODE INDEX:SUB: bytes"
for every value a download stored. The expected values are that program's dictionary (its
header lists it), CiA 301's abort codes and texts, and the bytes the server says it received,
not the tools' own account. Nothing is paced by sleeps: the test waits for "ready", for the
tools to exit, and for the server's lines.
"""
import os
import select
import subprocess
import sys

RIG, SERVER = sys.argv[1:3]
IFACE = os.environ.get("HANDRIG_VCAN_IFACE", "")
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message, flush=True)
    return condition


def rig(*args, expect_status=0):
    """Runs rig with the arguments; returns (stdout, stderr) after checking the exit status."""
    done = subprocess.run([RIG, *args], capture_output=True, text=True, timeout=120)
    shown = " ".join(args)
    print(f"$ rig {shown}\n  -> {done.returncode}: {done.stdout.strip()!r} {done.stderr.strip()!r}", flush=True)
    check(done.returncode == expect_status,
          f"rig {shown}: exit status {done.returncode}, expected {expect_status}; stderr {done.stderr!r}")
    return done.stdout, done.stderr


class Server:
    def __init__(self):
        self.process = subprocess.Popen([SERVER, IFACE, "0x10", "0x11"], stdout=subprocess.PIPE, text=True)
        self.buffer = ""

    def line(self, guard_s=30.0):
        """The server's next line; None if none within the guard (a hang guard, not a pace)."""
        while "\n" not in self.buffer:
            ready, _, _ = select.select([self.process.stdout], [], [], guard_s)
            if not ready:
                return None
            chunk = os.read(self.process.stdout.fileno(), 4096).decode()
            if not chunk:
                return None
            self.buffer += chunk
        line, self.buffer = self.buffer.split("\n", 1)
        return line

    def stop(self):
        self.process.terminate()
        try:
            status = self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()
            status = self.process.wait()
        check(status == 0, f"the test server exited with {status}")


def main():
    if not check(IFACE != "", "HANDRIG_VCAN_IFACE is not set: run under rig/bus/with_can_bus.sh"):
        return
    server = Server()
    try:
        if not check(server.line() == "ready", "the test server did not say ready"):
            return
        run_sdo(server)
        run_nmt()
        run_scan()
        # Whatever the tools sent, the server has stored nothing more than the lines seen:
        # no "wrote" line is left unread (the refused writes sent nothing).
        check(server.buffer == "", f"unread server output {server.buffer!r}")
    finally:
        server.stop()


def run_sdo(server):
    # Expedited upload, without and with a type: 0x00020192 little endian is 92 01 02 00, 131474.
    out, _ = rig("sdo", IFACE, "0x10", "read", "0x1000")
    check(out == "92 01 02 00 = 0x00020192 = 131474\n", f"read 0x1000: {out!r}")
    out, _ = rig("sdo", IFACE, "16", "read", "1018:2", "--type", "u32")
    check(out == "16 (0x00000010)\n", f"read 0x1018:2 of node 16: {out!r}")
    out, _ = rig("sdo", IFACE, "0x11", "read", "0x2002:0", "--type", "u16")
    check(out == "48879 (0xBEEF)\n", f"read 0x2002 of 0x11: {out!r}")
    # Segmented upload: the 38-byte device name.
    out, _ = rig("sdo", IFACE, "0x11", "read", "0x1008", "--type", "string")
    check(out == "handrig canopen test server node 0x11\n", f"read 0x1008 of 0x11: {out!r}")

    # Expedited download: 1000 = e8 03 00 00; the server says what it stored.
    out, _ = rig("sdo", IFACE, "0x10", "write", "0x2000", "1000", "--type", "u32")
    check(out == "node 0x10: 0x2000:0: written, 4 bytes\n", f"write 0x2000: {out!r}")
    check(server.line() == "wrote 0x10 0x2000:0: e8 03 00 00", "the server did not store 1000 at 0x2000")
    out, _ = rig("sdo", IFACE, "0x10", "read", "0x2000", "--type", "u32")
    check(out == "1000 (0x000003E8)\n", f"read back 0x2000: {out!r}")
    # Segmented download: 28 bytes, 4 full segments (the last one full too: n = 0, c = 1).
    text = "a longer text, four segments"
    out, _ = rig("sdo", IFACE, "0x11", "write", "0x2001", text, "--type", "string")
    check(out == f"node 0x11: 0x2001:0: written, {len(text)} bytes\n", f"write 0x2001: {out!r}")
    expected_bytes = " ".join(f"{ord(c):02x}" for c in text)
    check(server.line() == f"wrote 0x11 0x2001:0: {expected_bytes}", "the server did not store the text")
    out, _ = rig("sdo", IFACE, "0x11", "read", "0x2001", "--type", "string")
    check(out == text + "\n", f"read back 0x2001: {out!r}")
    # An expedited write of one byte to the write-only entry.
    rig("sdo", IFACE, "0x11", "write", "0x2003", "0x7f", "--type", "u8")
    check(server.line() == "wrote 0x11 0x2003:0: 7f", "the server did not store 0x7f at 0x2003")

    # The server's aborts (CiA 301 codes and texts), exit 1.
    _, err = rig("sdo", IFACE, "0x10", "read", "0x1018:7", expect_status=1)
    check(err == "rig sdo: node 0x10: 0x1018:7: SDO abort 0x06090011 (sub-index does not exist)\n",
          f"sub-index abort: {err!r}")
    _, err = rig("sdo", IFACE, "0x10", "read", "0x3000", expect_status=1)
    check(err == "rig sdo: node 0x10: 0x3000:0: SDO abort 0x06020000 (object does not exist in the object dictionary)\n",
          f"object abort: {err!r}")
    _, err = rig("sdo", IFACE, "0x10", "read", "0x2003", expect_status=1)
    check("SDO abort 0x06010001 (attempt to read a write only object)" in err, f"write-only abort: {err!r}")
    _, err = rig("sdo", IFACE, "0x10", "write", "0x2002", "1", "--type", "u16", expect_status=1)
    check("SDO abort 0x06010002 (attempt to write a read only object)" in err, f"read-only abort: {err!r}")
    _, err = rig("sdo", IFACE, "0x10", "write", "0x2000", "1", "--type", "u8", expect_status=1)
    check("SDO abort 0x06070013" in err, f"1 byte to a u32: {err!r}")

    # An absent node: a timeout, exit 1.
    _, err = rig("sdo", IFACE, "0x12", "read", "0x1000", "--timeout-ms", "300", expect_status=1)
    check(err == "rig sdo: node 0x12: 0x1000:0: no response within 300 ms\n", f"absent node: {err!r}")

    # Bad arguments: exit 2, naming the argument, nothing sent (the server logs no write).
    _, err = rig("sdo", IFACE, "0x10", "write", "0x2000", "4294967296", "--type", "u32", expect_status=2)
    check("VALUE: '4294967296' is out of the range of u32" in err, f"u32 range: {err!r}")
    _, err = rig("sdo", IFACE, "0x10", "write", "0x2000", "-1", "--type", "u16", expect_status=2)
    check("VALUE: '-1'" in err, f"negative u16: {err!r}")
    _, err = rig("sdo", IFACE, "200", "read", "0x1000", expect_status=2)
    check("NODE: '200'" in err, f"node 200: {err!r}")
    _, err = rig("sdo", IFACE, "0x10", "read", "0x10000", expect_status=2)
    check("INDEX: '0x10000'" in err, f"index: {err!r}")
    _, err = rig("sdo", IFACE, "0x10", "write", "0x2000", "5", expect_status=2)
    check("--type" in err, f"write without --type: {err!r}")
    rig("sdo", IFACE, "0x10", expect_status=2)
    # The next stored value is the next written: the refused ones left nothing behind.
    rig("sdo", IFACE, "0x10", "write", "0x2000", "0xCAFE", "--type", "u32")
    check(server.line() == "wrote 0x10 0x2000:0: fe ca 00 00", "a refused write reached the server")


def run_nmt():
    out, _ = rig("nmt", IFACE, "start", "0x10")
    check(out == "node 0x10: operational\n", f"nmt start: {out!r}")
    out, _ = rig("nmt", IFACE, "stop", "0x10")
    check(out == "node 0x10: stopped\n", f"nmt stop: {out!r}")
    out, _ = rig("nmt", IFACE, "pre-operational", "16")
    check(out == "node 0x10: pre-operational\n", f"nmt pre-operational: {out!r}")
    out, _ = rig("nmt", IFACE, "reset", "0x11")
    check(out == "node 0x11: boot-up\n", f"nmt reset: {out!r}")
    out, _ = rig("nmt", IFACE, "reset-communication", "0x11")
    check(out == "node 0x11: boot-up\n", f"nmt reset-communication: {out!r}")
    out, _ = rig("nmt", IFACE, "start", "0")
    check(out == "sent start to all nodes\n", f"nmt start all: {out!r}")
    _, err = rig("nmt", IFACE, "start", "0x12", "--timeout-ms", "300", expect_status=1)
    check(err == "rig nmt: node 0x12: no heartbeat showing operational within 300 ms\n", f"nmt absent: {err!r}")
    _, err = rig("nmt", IFACE, "jump", "0x10", expect_status=2)
    check("COMMAND: 'jump'" in err, f"nmt bad command: {err!r}")


def run_scan():
    # The scan waits the whole timeout for answers (it cannot know how many nodes there are);
    # 2 s leaves a loaded machine's User-Mode Linux ample time to answer 127 requests.
    out, _ = rig("scan", IFACE, "--timeout-ms", "2000")
    expected = "".join(
        f"node 0x{n:02X}: device type 0x00020192, vendor 0x00000A5A, product 0x{n:08X}, revision 0x00010002, "
        f"serial 0x{0x1000 + n:08X}, name \"handrig canopen test server node 0x{n:02X}\"\n" for n in (0x10, 0x11))
    check(out == expected, f"scan: {out!r}")


main()
if failures:
    print(f"{len(failures)} check(s) failed", flush=True)
    sys.exit(1)
print("all checks passed", flush=True)
