#!/usr/bin/env bash
# A concave flow that splits into two blocks carried by the walls: the run must end with exit 4
# (FlowSplit), not be stopped by the energy-budget monitor, and report a largest budget residual
# below LIMIT (relative to the energy turned over, sim/README.md "Hard cases").
# usage: split_flow_budget.sh GRANULAR_SIM SCENE OUTDIR LIMIT
set -euo pipefail
sim=$1 scene=$2 out=$3 limit=$4
rm -rf "$out"
rc=0
log=$("$sim" run "$scene" --out "$out" --quiet --set cell.size=[6,6,12] --set particles.phi=0.45 \
  --set flow.g=2e-4 --set run.dt_over_tc=0.04 --set run.strain_homogeneous=2 --set run.strain_prepare=20 \
  --set run.strain_measure=3 --set run.sample_every=0.05 2>&1) || rc=$?
printf '%s\n' "$log" | grep -v '^timing'
[ "$rc" -eq 4 ] || { echo "FAIL: exit $rc, expected 4 (the flow splits)"; exit 1; }
largest=$(printf '%s\n' "$log" | sed -n 's/^stability .*max_budget_residual=\([^ ]*\).*/\1/p')
[ -n "$largest" ] || { echo "FAIL: no stability line"; exit 1; }
awk -v r="$largest" -v l="$limit" 'BEGIN { exit !(r < 0 ? -r < l : r < l) }' \
  || { echo "FAIL: largest budget residual $largest is not below $limit"; exit 1; }
echo "split, largest budget residual $largest < $limit"
