#!/bin/bash
# with_can_bus.sh [--workdir DIR] [--] COMMAND [ARGS...]
#
# Runs COMMAND with a real SocketCAN bus of three virtual interfaces, whose names it exports as
# HANDRIG_VCAN_IFACE, HANDRIG_VCAN_IFACE2 and HANDRIG_VCAN_IFACE3 (HANDRIG_VCAN_VIA says "native"
# or "uml"), and exits with COMMAND's status. `rig run` uses it to give an experiment a bus (one
# interface, or three for bus_per_finger); the vcan tests run under it. Where the bus comes from,
# first that works:
#   1. HANDRIG_VCAN_IFACE (and optionally ..._IFACE2, ..._IFACE3) name existing interfaces (can0 in
#      the lab): use them; a missing second or third repeats the first.
#   2. This kernel has vcan and we may create interfaces: create three, delete them afterwards.
#   3. Otherwise boot Debian's User-Mode Linux (/usr/bin/linux.uml) with the host file system as
#      root, which brings its own CAN stack and needs no privileges; COMMAND runs inside it with
#      vcan0, vcan1 and vcan2. A boot costs about 4 s: run a whole test executable per call.
# HANDRIG_VCAN_MODE=native|uml forces one path (native = 1 or 2). If no bus can be had, it says
# why and exits 2: a test without a bus must fail, never pass by skipping.
# HANDRIG_VCAN_KEEP=1 keeps the UML run directory (console log) for inspection.
#
# Stopping: SIGTERM, SIGINT or SIGHUP ends COMMAND before this script exits, which then removes
# what it made (the interfaces it created, the UML run directory) and exits 128 + the signal, or
# natively COMMAND's own status. Natively COMMAND gets SIGTERM and is waited for; User-Mode Linux
# is killed, as a process group: the UML kernel forks helper processes that outlive a kill of its
# main process alone. COMMAND and UML have SIGTERM as parent-death signal
# (setpriv, util-linux), so a SIGKILL of this script still stops them (UML halts on SIGTERM,
# helpers included). `rig run` starts this script with SIGTERM as its parent-death signal, so a
# runner killed at any moment takes its bus with it (rig/run/src/run_watchdog.hpp).
set -u

created_ifaces=()
run_dir=""
child=""       # the one process this script waits for: COMMAND (native) or linux.uml
child_kind=""  # native | uml, set before the child is started
stop_signal=0
pdeathsig=()
command -v setpriv >/dev/null && pdeathsig=(setpriv --pdeathsig TERM --)

cleanup() {
  local name
  for name in "${created_ifaces[@]}"; do ip link delete "$name" 2>/dev/null; done
  if [ -n "$run_dir" ] && [ "${HANDRIG_VCAN_KEEP:-0}" != 1 ]; then rm -rf "$run_dir"; fi
}
trap cleanup EXIT

# Starts the child in the background, in a process group of its own whose id is its pid from the
# fork on (job control, for this one command: bash sets the group in parent and child; linux.uml's
# own setsid(2) then fails, as it does for a group leader, and UML stays in it): so
# `kill -- -$child` reaches it and, for UML, its helpers, at any moment, and never a process of
# someone else's (a group exists only while it has members).
start_child() {
  set -m
  "${pdeathsig[@]}" "$@" <&0 &
  child=$!
  set +m
}

# A request to stop ($1: the signal's number). The child runs in the background and is waited
# for with `wait`, which a trapped signal interrupts at once (a foreground command would hold the
# trap until it ended by itself); the main line goes on when the child has ended.
on_stop() {
  [ "$stop_signal" = 0 ] || return 0
  stop_signal=$1
  local pid="${child:-${!:-}}"  # $!: started, but $child not yet set
  if [ -z "$child_kind" ] || [ -z "$pid" ]; then exit $((128 + stop_signal)); fi
  case "$child_kind" in
    native) kill -TERM -- -"$pid" 2>/dev/null ;;
    uml) kill -KILL -- -"$pid" 2>/dev/null ;;
  esac
}
trap 'on_stop 15' TERM
trap 'on_stop 2' INT
trap 'on_stop 1' HUP

# Whether process $1 is still this shell's child, perhaps a zombie: its parent in /proc is this
# shell (a pid reused by another process, once ours has been reaped, would not be).
is_our_child() {
  local stat
  { read -r stat <"/proc/$1/stat"; } 2>/dev/null || return 1
  stat=${stat##*) }  # after the command name, which may hold spaces: state, ppid, ...
  set -- $stat
  [ "${2:-}" = "$$" ]
}

# Waits until $child has ended and sets child_status: a `wait` that a trap interrupted (the child
# still there) is repeated.
wait_for_child() {
  while :; do
    wait "$child"
    child_status=$?
    is_our_child "$child" || return 0
  done
}

workdir="$PWD"
while [ $# -gt 0 ]; do
  case "$1" in
    --workdir) workdir="$2"; shift 2 ;;
    --) shift; break ;;
    *) break ;;
  esac
done
if [ $# -eq 0 ]; then
  echo "usage: $0 [--workdir DIR] [--] COMMAND [ARGS...]" >&2
  exit 2
fi

mode="${HANDRIG_VCAN_MODE:-auto}"
uml_kernel="${HANDRIG_UML_KERNEL:-/usr/bin/linux.uml}"
script_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
fail_no_bus() {
  echo "with_can_bus.sh: no SocketCAN bus: $*" >&2
  exit 2
}

is_can_iface() { [ -e "/sys/class/net/$1" ] && [ "$(cat "/sys/class/net/$1/type" 2>/dev/null)" = 280 ]; }

run_native() {
  export HANDRIG_VCAN_IFACE="$1" HANDRIG_VCAN_IFACE2="$2" HANDRIG_VCAN_IFACE3="$3" HANDRIG_VCAN_VIA=native
  cd "$workdir" || exit 2
  child_kind=native
  start_child "${@:4}"
  wait_for_child
  exit "$child_status"  # the EXIT trap deletes interfaces that we created
}

# Creates three vcan interfaces with per-run names (so that parallel runs never share or delete
# each other's bus) and sets created_ifaces; fails if this kernel or user cannot.
try_create_native() {
  local name
  modprobe vcan 2>/dev/null
  for name in "hrv${$}a" "hrv${$}b" "hrv${$}c"; do
    created_ifaces+=("$name")  # before it exists: a stop in between must not leave it behind
    if ! { ip link add dev "$name" type vcan && ip link set up "$name"; } 2>/dev/null; then
      for name in "${created_ifaces[@]}"; do ip link delete "$name" 2>/dev/null; done
      created_ifaces=()
      return 1
    fi
  done
}

if [ "$mode" != uml ]; then
  if [ -n "${HANDRIG_VCAN_IFACE:-}" ]; then
    is_can_iface "$HANDRIG_VCAN_IFACE" || fail_no_bus "HANDRIG_VCAN_IFACE=$HANDRIG_VCAN_IFACE is not a CAN interface here"
    for named in "${HANDRIG_VCAN_IFACE2:-}" "${HANDRIG_VCAN_IFACE3:-}"; do
      [ -z "$named" ] || is_can_iface "$named" || fail_no_bus "$named (HANDRIG_VCAN_IFACE2/3) is not a CAN interface here"
    done
    run_native "$HANDRIG_VCAN_IFACE" "${HANDRIG_VCAN_IFACE2:-$HANDRIG_VCAN_IFACE}" \
      "${HANDRIG_VCAN_IFACE3:-$HANDRIG_VCAN_IFACE}" "$@"
  fi
  if try_create_native; then
    run_native "${created_ifaces[0]}" "${created_ifaces[1]}" "${created_ifaces[2]}" "$@"
  fi
  [ "$mode" = native ] && fail_no_bus "HANDRIG_VCAN_MODE=native, but this kernel cannot create a vcan interface (no vcan module, or no permission) and HANDRIG_VCAN_IFACE is not set"
fi

[ -x "$uml_kernel" ] || fail_no_bus "this kernel has no usable vcan and $uml_kernel is missing (apt-get install user-mode-linux), or set HANDRIG_VCAN_IFACE"

# A run directory without dots: the kernel command line swallows words containing a dot.
run_dir="$(mktemp -d /tmp/handrig_vcan_XXXXXXXX)" || fail_no_bus "cannot create a run directory in /tmp"

# The command travels in a file: the kernel command line would mangle arguments.
{
  echo "cd $(printf '%q' "$workdir") || exit 93"
  printf 'export PATH=%q\n' "$PATH"
  echo "export HANDRIG_VCAN_IFACE=vcan0 HANDRIG_VCAN_IFACE2=vcan1 HANDRIG_VCAN_IFACE3=vcan2 HANDRIG_VCAN_VIA=uml"
  printf 'export TMPDIR=%q\n' "$run_dir"
  # The host's clock at boot, so a test can check that the guest's clock (and so its kernel
  # receive timestamps) follows the host's.
  echo "export HANDRIG_VCAN_HOST_BOOT_NS=$(date +%s%N)"
  # Pass the test runner's settings through (gtest filters, output files, our own knobs).
  while IFS='=' read -r name _; do
    case "$name" in
      GTEST_*|HANDRIG_BENCH_*|HANDRIG_TEST_*|LANG|LC_*) printf 'export %s=%q\n' "$name" "${!name}" ;;
    esac
  done < <(env)
  printf 'exec'
  printf ' %q' "$@"
  echo
} >"$run_dir/command.sh"

# linux.uml is this script's own child, not GNU timeout's (which would sit between, in a process
# group of its own, and on its timeout kill the kernel's main process only, leaving the helpers):
# its process group is then $child's, which its helpers and the host processes of the guest's
# programs join. The hang guard (HANDRIG_UML_TIMEOUT, 900 s) is a sleep that signals this script;
# guard and sleep die with this script (setpriv).
child_kind=uml
start_child env TMPDIR="$run_dir" \
  "$uml_kernel" mem=384M root=/dev/root rootfstype=hostfs rootflags=/ rw quiet \
  uml_dir="$run_dir" con=null con0=fd:0,fd:1 init="$script_dir/uml_init.sh" \
  HANDRIG_UML_RUN_DIR="$run_dir" </dev/null >"$run_dir/console" 2>&1
uml_timeout="${HANDRIG_UML_TIMEOUT:-900}"
timed_out=0
trap 'timed_out=1; kill -KILL -- -"$child" 2>/dev/null' USR1
"${pdeathsig[@]}" /bin/sh -c '"$@" && kill -USR1 "$0"' "$$" "${pdeathsig[@]}" sleep "$uml_timeout" </dev/null >/dev/null 2>&1 &
guard=$!
wait_for_child
uml_status=$child_status
kill "$guard" 2>/dev/null
# Helpers that a kernel which crashed (or was OOM-killed) leaves behind; after a halt there are
# none, and the group is then gone too. Not the pid alone: it may be someone else's by now.
kill -KILL -- -"$child" 2>/dev/null
if [ "$stop_signal" != 0 ]; then
  echo "with_can_bus.sh: stopped by signal $stop_signal: User-Mode Linux killed" >&2
  exit $((128 + stop_signal))
fi
[ "$timed_out" = 1 ] && echo "with_can_bus.sh: User-Mode Linux still ran after $uml_timeout s (HANDRIG_UML_TIMEOUT): killed" >&2

[ -f "$run_dir/stdout" ] && cat "$run_dir/stdout"
[ -f "$run_dir/stderr" ] && cat "$run_dir/stderr" >&2
if [ ! -s "$run_dir/status" ]; then
  echo "with_can_bus.sh: User-Mode Linux ended (status $uml_status) without reporting the command's status; console:" >&2
  tail -n 30 "$run_dir/console" >&2
  exit 2
fi
status="$(cat "$run_dir/status")"
case "$status" in
  90|91|92)
    echo "with_can_bus.sh: no SocketCAN bus inside User-Mode Linux (init status $status):" >&2
    cat "$run_dir/setup.log" >&2
    exit 2 ;;
  93) echo "with_can_bus.sh: cannot enter $workdir inside User-Mode Linux" >&2; exit 2 ;;
esac
exit "$status"
