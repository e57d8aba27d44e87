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
set -u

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
created_ifaces=()

fail_no_bus() {
  echo "with_can_bus.sh: no SocketCAN bus: $*" >&2
  exit 2
}

is_can_iface() { [ -e "/sys/class/net/$1" ] && [ "$(cat "/sys/class/net/$1/type" 2>/dev/null)" = 280 ]; }

run_native() {
  export HANDRIG_VCAN_IFACE="$1" HANDRIG_VCAN_IFACE2="$2" HANDRIG_VCAN_IFACE3="$3" HANDRIG_VCAN_VIA=native
  cd "$workdir" || exit 2
  "${@:4}"
  exit $?  # the EXIT trap deletes interfaces that we created
}

# Creates three vcan interfaces with per-run names (so that parallel runs never share or delete
# each other's bus) and sets created_ifaces; fails if this kernel or user cannot.
try_create_native() {
  local name
  modprobe vcan 2>/dev/null
  for name in "hrv${$}a" "hrv${$}b" "hrv${$}c"; do
    if ! { ip link add dev "$name" type vcan && ip link set up "$name"; } 2>/dev/null; then
      ip link delete "$name" 2>/dev/null
      for name in "${created_ifaces[@]}"; do ip link delete "$name" 2>/dev/null; done
      created_ifaces=()
      return 1
    fi
    created_ifaces+=("$name")
  done
  trap 'for i in "${created_ifaces[@]}"; do ip link delete "$i" 2>/dev/null; done' EXIT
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
cleanup() { [ "${HANDRIG_VCAN_KEEP:-0}" = 1 ] || rm -rf "$run_dir"; }
trap cleanup EXIT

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

TMPDIR="$run_dir" timeout --kill-after=10 "${HANDRIG_UML_TIMEOUT:-900}" \
  "$uml_kernel" mem=384M root=/dev/root rootfstype=hostfs rootflags=/ rw quiet \
  uml_dir="$run_dir" con=null con0=fd:0,fd:1 init="$script_dir/uml_init.sh" \
  HANDRIG_UML_RUN_DIR="$run_dir" </dev/null >"$run_dir/console" 2>&1
uml_status=$?

[ -f "$run_dir/stdout" ] && cat "$run_dir/stdout"
[ -f "$run_dir/stderr" ] && cat "$run_dir/stderr" >&2
if [ ! -f "$run_dir/status" ]; then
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
