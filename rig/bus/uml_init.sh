#!/bin/sh
# PID 1 inside User-Mode Linux (started by with_can_bus.sh): bring up a real SocketCAN stack with
# vcan0, vcan1 and vcan2, run the command described in $HANDRIG_UML_RUN_DIR/command.sh, hand its exit
# status back to the host, and halt. The root file system is the host's (hostfs), so the build
# tree and the host's tools are used in place.
export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
export HOME=/root
run_dir="$HANDRIG_UML_RUN_DIR"

finish() {
  echo "$1" > "$run_dir/status"
  echo "$1" > /proc/exitcode
  sync
  halt -f
}

# Before these mounts /proc and /sys show the host's: a write to /sys would land on the host.
mount -t proc proc /proc || finish 90
mount -t sysfs sysfs /sys || finish 90
mount -t tmpfs tmpfs /dev/shm 2>/dev/null

modules="/usr/lib/uml/modules/$(uname -r)/kernel"
for module in net/can/can.ko net/can/can-raw.ko net/can/can-bcm.ko net/can/can-gw.ko \
              drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
  if ! insmod "$modules/$module" 2>>"$run_dir/setup.log"; then
    echo "handrig UML init: insmod $modules/$module failed" >>"$run_dir/setup.log"
    finish 91
  fi
done
# The plug qdisc lets a test fill an interface's transmit queue on purpose (ENOBUFS); optional.
insmod "/usr/lib/uml/modules/$(uname -r)/kernel/net/sched/sch_plug.ko" 2>>"$run_dir/setup.log"
ip link set up lo
for iface in vcan0 vcan1 vcan2; do
  if ! { ip link add dev "$iface" type vcan && ip link set up "$iface"; } 2>>"$run_dir/setup.log"; then
    echo "handrig UML init: cannot create $iface" >>"$run_dir/setup.log"
    finish 92
  fi
done

# The command runs as a child, so PID 1 survives to report its status.
/bin/sh "$run_dir/command.sh" >"$run_dir/stdout" 2>"$run_dir/stderr" </dev/null
finish $?
