#!/usr/bin/env bash
# The main job: the paper's first experiment (Section VIII-C, the 100 mm lift; Figs. 15 and 19)
# run end to end on a SocketCAN bus, and its report. `rig run` starts the emulated hand
# (`rig emulate`) and the controller (`rig control`) as processes on the bus the machine can give:
# vcan where the kernel has it and we may create interfaces, User-Mode Linux otherwise (about
# a minute here); docs/experiments.md. Prints where the run and its report are.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/tools/install-deps.sh"
cmake -S "$root" -B "$root/build/release" -G Ninja -DCMAKE_BUILD_TYPE=Release -DHANDRIG_WERROR=ON >/dev/null
cmake --build "$root/build/release" -j "$(nproc)" --target rig
rig="$root/build/release/rig/cli/rig"
out="$root/build/runs"
mkdir -p "$out"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
"$rig" run "$root/rig/experiments/paper-lift.yaml" --out "$out" | tee "$log"
run_dir=$(sed -n 's/^rig run: .* -> //p' "$log" | head -n 1)
if [ -z "$run_dir" ] || [ ! -f "$run_dir/summary.json" ]; then
  echo "run-main: rig run did not name its run directory" >&2
  exit 1
fi
"$rig" report "$run_dir"
echo "run:    $run_dir (summary.json, signals.csv, plant.csv, events.jsonl, bus.log, config.yaml)"
echo "report: $run_dir/report/report.md (Fig. 15: $run_dir/report/fig15-finger-z-forces.png, Fig. 19: $run_dir/report/fig19-object-trajectory.png)"
