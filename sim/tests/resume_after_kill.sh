#!/usr/bin/env bash
# A run killed with SIGKILL in its measuring window and continued with --resume must end with
# the same trajectory as an uninterrupted run (bit for bit: granular-trajectory-compare, the same
# datasets, shapes, frames and bytes), and an interrupted file must be refused by the analysis
# until it is complete. Mutation twin: the resumed trajectory with its last frame dropped must not
# compare equal (h5diff's exit code is 0 there: "not comparable").
# usage: resume_after_kill.sh GRANULAR_SIM GRANULAR_ANALYSIS SCENE OUTDIR GRANULAR_TRAJECTORY_COMPARE
set -euo pipefail
sim=$1 analysis=$2 scene=$3 out=$4 compare=$5
rm -rf "$out"
mkdir -p "$out"
set_args=(--set cell.size=[8,8,8] --set run.strain_compress=0.2 --set run.strain_prepare=0.3
          --set run.strain_measure=1.5 --set run.sample_every=0.05)

"$sim" run "$scene" --out "$out/whole" "${set_args[@]}" --quiet >/dev/null

# Killed once the checkpoint counts a few frames of the measuring window.
. "$(dirname "$0")/kill_in_window.sh"
kill_in_window "$out/killed" "$sim" run "$scene" --out "$out/killed" "${set_args[@]}" --quiet --checkpoint-every 0 >/dev/null
kept=$(h5dump -a /frames "$out/killed/checkpoint.h5" | sed -n 's/^ *(0): *\([0-9]*\).*/\1/p')
echo "killed with $kept frames counted by the checkpoint"

if "$analysis" diffusion "$out/killed/trajectory.h5" --out "$out/killed_analysis" 2>"$out/refused.txt"; then
  echo "FAIL: the analysis accepted an interrupted trajectory"; exit 1
fi
grep -q "incomplete" "$out/refused.txt" || { echo "FAIL: unexpected message: $(cat "$out/refused.txt")"; exit 1; }

"$sim" run "$scene" --out "$out/killed" "${set_args[@]}" --quiet --resume >/dev/null
"$compare" "$out/whole/trajectory.h5" "$out/killed/trajectory.h5" || { echo "FAIL: the resumed trajectory differs"; exit 1; }

# The twin: a frame lost must be found.
cp "$out/killed/trajectory.h5" "$out/dropped.h5"
"$compare" --drop-last-frame "$out/dropped.h5"
status=0
"$compare" "$out/whole/trajectory.h5" "$out/dropped.h5" || status=$?
[ "$status" = 1 ] || { echo "FAIL: a trajectory with a frame dropped compared as $status, not 1 (different)"; exit 1; }
echo "resumed trajectory identical to the uninterrupted one; the one with a frame dropped is not"
