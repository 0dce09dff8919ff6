#!/usr/bin/env bash
# A timestep of t_c/5 or larger: the run must stop with exit 3 and a one-line message naming
# dt/t_c (energy-budget monitor at the first frames of the measuring window, or the overlap / NaN
# monitor from the first step), the frames written so far must stay readable and the file marked
# incomplete, so that the analysis refuses it.
# usage: large_timestep.sh GRANULAR_SIM GRANULAR_ANALYSIS SCENE OUTDIR DT_OVER_TC REGEX [--set k=v ...]
# (the --set options choose the cell and the strains of the case)
set -euo pipefail
sim=$1 analysis=$2 scene=$3 out=$4 ratio=$5 regex=$6
shift 6
. "$(dirname "$0")/expect_one_line.sh"
rm -rf "$out"
expect_one_line 3 "$regex" "$sim" run "$scene" --out "$out" --quiet "$@" --set run.dt_over_tc="$ratio"
if [ -e "$out/trajectory.h5" ]; then
  # the frames written before the stop are intact: readable in full by the HDF5 library
  frames=$(h5ls -r "$out/trajectory.h5" | sed -n 's|^/particles/all/position/time *Dataset {\([0-9]*\).*|\1|p')
  echo "frames kept: ${frames:-none}"
  [ "${frames:-0}" -ge 1 ] || { echo "FAIL: no frame kept"; exit 1; }
  h5dump -d /particles/all/position/value "$out/trajectory.h5" >/dev/null || { echo "FAIL: frames unreadable"; exit 1; }
  [ "$(h5dump -a /parameters/complete "$out/trajectory.h5" | grep -A1 'DATA {' | tail -1 | tr -d ' ')" = "(0):0" ] \
    || { echo "FAIL: trajectory not marked incomplete"; exit 1; }
  expect_one_line 2 "trajectory.h5: incomplete trajectory" "$analysis" diffusion "$out/trajectory.h5" --out "$out/analysis"
fi
echo "stopped as expected at dt = $ratio t_c"
