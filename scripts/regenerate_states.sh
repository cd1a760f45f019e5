#!/bin/bash
# Make every shipped state again, as the seed-1 output of the shipped
# scenario that writes it, in the order they depend on each other, and
# optionally under edits (issue 22: the start states of a candidate
# parameter set before it is adopted; book, "Calibration").
#
#   scripts/regenerate_states.sh OUT_DIR [--jobs N] [--set PATH=VALUE]...
#
# Copies scenarios/ to OUT_DIR/scenarios and runs, with
# `tessera run --seed 1 --set …` (tessera on PATH), stage by stage:
#
#   initial_optimization                 → states/relaxed.state.json
#   equilibration                        → states/equilibrated.state.json
#   homeostasis_equilibrated_<rule>      → states/homeostatic_<rule>.state.json
#   half_stiffness_<rule>                → states/homeostatic_<rule>_half.state.json
#
# Each stage's runs go N at a time (default: every core) into
# OUT_DIR/runs/<scenario>, and their final.state.json is copied into
# OUT_DIR/scenarios/states/ before the next stage reads it. Then
#
#   tessera reproduce --scenarios OUT_DIR/scenarios --set … (the same edits)
#
# is the reproduction from start states made under the edits, not under the
# shipped parameters. Without edits the states are the shipped ones again
# (the invariant of book, "Snapshots"). An existing OUT_DIR is refused.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
usage="usage: $0 OUT_DIR [--jobs N] [--set PATH=VALUE]..."
[ $# -ge 1 ] || { echo "$usage" >&2; exit 2; }
out=$1; shift
jobs=$(nproc)
sets=()
while [ $# -gt 0 ]; do
  case $1 in
    --jobs) [ $# -ge 2 ] || { echo "$usage" >&2; exit 2; }; jobs=$2; shift 2 ;;
    --set) [ $# -ge 2 ] || { echo "$usage" >&2; exit 2; }; sets+=(--set "$2"); shift 2 ;;
    *) echo "$0: unknown argument \`$1\`; $usage" >&2; exit 2 ;;
  esac
done
command -v tessera >/dev/null || { echo "$0: tessera is not on PATH (cargo build --release; PATH=target/release:\$PATH)" >&2; exit 2; }
[ -e "$out" ] && { echo "$0: $out exists; choose a new directory" >&2; exit 2; }
mkdir -p "$out/runs"
cp -r "$here/scenarios" "$out/scenarios"
scen="$out/scenarios"

rules="area none perimeter random shape"
# stage: "scenario:state" pairs
stages=(
  "initial_optimization:relaxed"
  "equilibration:equilibrated"
  "$(for r in $rules; do printf 'homeostasis_equilibrated_%s:homeostatic_%s ' "$r" "$r"; done)"
  "$(for r in $rules; do printf 'half_stiffness_%s:homeostatic_%s_half ' "$r" "$r"; done)"
)

run_one() {  # scenario state
  local log="$out/runs/$1.log"
  if tessera run "$scen/$1.ron" --seed 1 "${sets[@]}" --out "$out/runs/$1" >"$log" 2>&1; then
    cp "$out/runs/$1/final.state.json" "$scen/states/$2.state.json"
    echo "$1 → states/$2.state.json"
  else
    echo "$1 failed (exit $?): see $log" >&2
    return 1
  fi
}

for stage in "${stages[@]}"; do
  pids=()
  for pair in $stage; do
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
    run_one "${pair%%:*}" "${pair##*:}" &
    pids+=($!)
  done
  failed=0
  for p in "${pids[@]}"; do wait "$p" || failed=1; done
  [ $failed -eq 0 ] || { echo "$0: a run of this stage failed; the later stages were not run" >&2; exit 1; }
done
echo "states in $scen/states"
