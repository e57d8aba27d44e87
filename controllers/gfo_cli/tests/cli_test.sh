#!/usr/bin/env bash
# gfo as a user meets it: exit status 0 optimal, 2 infeasible, 3 max iterations, 1 invalid input
# with a one-line message on stderr that names the field (and contact), never a crash.
set -u
gfo=$1
problems=$2
repro=$3  # the optimizer's regression inputs (controllers/gfo/tests/data/repro)
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
failures=0
pass=0

expect() {  # expect NAME STATUS STDERR_PATTERN -- ARGS...
  local name=$1 status=$2 pattern=$3
  shift 4
  "$gfo" "$@" >"$scratch/out" 2>"$scratch/err"
  local got=$?
  local lines
  lines=$(wc -l <"$scratch/err")
  if [ "$got" -ne "$status" ]; then
    echo "FAIL $name: exit $got, expected $status; stderr: $(cat "$scratch/err")"; failures=$((failures + 1)); return
  fi
  if [ -n "$pattern" ]; then
    if ! grep -q -- "$pattern" "$scratch/err" || [ "$lines" -ne 1 ]; then
      echo "FAIL $name: stderr should be one line matching '$pattern', got: $(cat "$scratch/err")"; failures=$((failures + 1)); return
    fi
  fi
  pass=$((pass + 1))
}

bad() {  # bad NAME PATTERN JSON
  printf '%s' "$3" >"$scratch/$1.json"
  expect "$1" 1 "$2" -- solve "$scratch/$1.json"
}

expect optimal 0 "" -- solve "$problems/paper.json"
expect optimal-bhm 0 "" -- solve "$problems/paper.json" --representation bhm --algorithm dual-newton
# The issue's example: two fingers at right angles cannot lift the object (each one's normal
# force must be carried by the other's friction: N1 <= 0.4 N2 and N2 <= 0.5 N1).
expect example 2 "" -- solve "$problems/cli-only/issue-example.json" --algorithm interior-point
expect example-dual 2 "" -- solve "$problems/cli-only/issue-example.json" --algorithm dual-newton
expect infeasible-range 2 "" -- solve "$problems/infeasible-torque-about-line.json"
expect infeasible-cones 2 "" -- solve "$problems/infeasible-pulled-away.json" --algorithm dual-newton
expect infeasible-cones-primal 2 "" -- solve "$problems/infeasible-pulled-away.json" --algorithm newton-estimated
expect max-iterations 3 "" -- solve "$problems/paper.json" --algorithm dikin-euclidean --initial gradient --max-iterations 1
grep -q '"status": "max_iterations"' "$scratch/out" || { echo "FAIL max-iterations: status field"; failures=$((failures + 1)); }

contact='{"position": [0.1, 0, 0], "normal": [-1, 0, 0], "model": "pcwf", "mu": 0.5}'
bad missing-contacts 'contacts: is missing' '{"wrench": [0,0,0,0,0,0]}'
bad missing-wrench 'wrench: is missing' "{\"contacts\": [$contact]}"
bad short-wrench 'wrench: must be an array of 6 numbers' "{\"contacts\": [$contact], \"wrench\": [0,0,0]}"
bad zero-normal 'contacts\[1\].normal: must not be zero' "{\"contacts\": [$contact, {\"position\": [0,0,0], \"normal\": [0,0,0], \"model\": \"pcwf\", \"mu\": 0.5}], \"wrench\": [0,0,0,0,0,0]}"
bad mu-zero 'contacts\[0\].mu: must be > 0' '{"contacts": [{"position": [0.1,0,0], "normal": [-1,0,0], "model": "pcwf", "mu": 0}], "wrench": [0,0,0,0,0,0]}'
bad mu-negative 'contacts\[0\].mu: must be > 0' '{"contacts": [{"position": [0.1,0,0], "normal": [-1,0,0], "model": "pcwf", "mu": -0.5}], "wrench": [0,0,0,0,0,0]}'
bad soft-without-mu-t 'contacts\[0\].mu_t: is missing' '{"contacts": [{"position": [0.1,0,0], "normal": [-1,0,0], "model": "soft", "mu": 0.5}], "wrench": [0,0,0,0,0,0]}'
bad bad-model 'contacts\[0\].model: must be' '{"contacts": [{"position": [0.1,0,0], "normal": [-1,0,0], "model": "hard", "mu": 0.5}], "wrench": [0,0,0,0,0,0]}'
bad nan-literal 'malformed JSON' "{\"contacts\": [$contact], \"wrench\": [NaN,0,0,0,0,0]}"
bad nan-string 'wrench\[0\]: must be a number' "{\"contacts\": [$contact], \"wrench\": [\"NaN\",0,0,0,0,0]}"
bad overflow 'malformed JSON: .*number overflow' '{"contacts": [{"position": [1e999,0,0], "normal": [-1,0,0], "model": "pcwf", "mu": 0.5}], "wrench": [0,0,0,0,0,0]}'
bad malformed 'malformed JSON' '{"contacts": [ '
bad not-object 'problem: must be a JSON object' '[1, 2]'
bad missing-position 'contacts\[0\].position: is missing' '{"contacts": [{"normal": [-1,0,0], "model": "pcwf", "mu": 0.5}], "wrench": [0,0,0,0,0,0]}'
expect unreadable 1 "cannot read" -- solve "$scratch/does-not-exist.json"
expect directory 1 "is a directory, not a problem file" -- solve "$scratch"
bad unknown-key 'contacts\[0\].max_normal_forse: unknown key' '{"contacts": [{"position": [0.1,0,0], "normal": [-1,0,0], "model": "pcwf", "mu": 0.5, "max_normal_forse": 3}], "wrench": [0,0,0,0,0,0]}'
bad unknown-top-key 'wrenchh: unknown key' "{\"contacts\": [$contact], \"wrench\": [0,0,0,0,0,0], \"wrenchh\": 1}"
bad duplicate-key 'mu: duplicate key' '{"contacts": [{"position": [0.1,0,0], "normal": [-1,0,0], "model": "pcwf", "mu": 0.5, "mu": 0.9}], "wrench": [0,0,0,0,0,0]}'
bad too-many-contacts 'contacts: 501 contacts: more than 500 contacts' "{\"contacts\": [$(for i in $(seq 501); do printf '%s,' "$contact"; done | sed 's/,$//')], \"wrench\": [0,0,0,0,0,0]}"
# A normal-force limit must be > 0 (exit 1, the field named), whatever the algorithm.
limited() { printf '{"contacts": [%s, {"position": [-0.1,0,0], "normal": [1,0,0], "model": "pcwf", "mu": 0.5, "max_normal_force": %s}], "wrench": [0,0,0,0,0,0]}' "$contact" "$1"; }
bad limit-zero 'contacts\[1\].max_normal_force: must be > 0' "$(limited 0)"
bad limit-negative 'contacts\[1\].max_normal_force: must be > 0' "$(limited -4.5)"
bad limit-string 'contacts\[1\].max_normal_force: must be a number' "$(limited '"4.5"')"
printf '%s' "$(limited 0)" >"$scratch/limit-zero-ip.json"
expect limit-zero-interior-point 1 'contacts\[1\].max_normal_force: must be > 0' -- solve "$scratch/limit-zero-ip.json" --algorithm interior-point
bad wrench-too-large 'wrench: wrench component beyond 1e9' "{\"contacts\": [$contact], \"wrench\": [0,0,2e9,0,0,0]}"
# --repeat N: N more in-process cold solves, their median and p99 beside the first solve's time.
expect repeat 0 "" -- solve "$problems/paper.json" --repeat 5
grep -q '"count": 5' "$scratch/out" && grep -q '"first_solve_time_us"' "$scratch/out" ||
  { echo "FAIL repeat: no repeated_solves.count 5 or first_solve_time_us"; failures=$((failures + 1)); }
expect repeat-zero 1 "" -- solve "$problems/paper.json" --repeat 0
# A solve that cannot certify its answer says so, with the reason on stderr (exit 4).
expect numerical-failure 4 "gfo: numerical_failure: " -- solve "$repro/newton-recursive-false-optimal-163x.json" --algorithm newton-recursive
grep -q '"reason": ' "$scratch/out" || { echo "FAIL numerical-failure: no reason in the JSON"; failures=$((failures + 1)); }
# No initial point, no forces: the centre ray alone leaves a cone on this grasp; the output says
# why and prints no contact forces (it once printed the workspace's zeros as if they were an answer).
expect no-initial-point 3 "gfo: max_iterations: the initial-point method" -- solve "$repro/gravity-3contacts-primal-numerical-failure.json" --initial centre-ray
if grep -q '"contacts"' "$scratch/out" || ! grep -q '"objective": null' "$scratch/out"; then
  echo "FAIL no-initial-point: forces printed without an initial point"; failures=$((failures + 1))
fi
# Auto's dual start, with its continuation in the wrench, gets there (its admissible forces are
# unbounded and the optimum lies far out), and says so; Han's phase I in the block structure,
# asked for, finds a point too.
expect dual-start 0 "" -- solve "$repro/gravity-3contacts-primal-numerical-failure.json"
grep -q '"method": "dual"' "$scratch/out" || { echo "FAIL dual-start: initial_point.method is not dual"; failures=$((failures + 1)); }
expect han-blocks 0 "" -- solve "$repro/gravity-3contacts-primal-numerical-failure.json" --initial han-blocks
grep -q '"method": "han-blocks"' "$scratch/out" || { echo "FAIL han-blocks: initial_point.method is not han-blocks"; failures=$((failures + 1)); }

echo "gfo_cli_test: $pass passed, $failures failed"
[ "$failures" -eq 0 ]
