#!/usr/bin/env bash
# A run killed with SIGKILL and continued with --resume must end with the same trajectory as an
# uninterrupted run (bit for bit: h5diff with no tolerance), and an interrupted file must be
# refused by the analysis until it is complete.
# usage: resume_after_kill.sh GRANULAR_SIM GRANULAR_ANALYSIS SCENE OUTDIR
set -euo pipefail
sim=$1 analysis=$2 scene=$3 out=$4
rm -rf "$out"
mkdir -p "$out"
set_args=(--set cell.size=[8,8,8] --set run.strain_compress=0.2 --set run.strain_prepare=0.3
          --set run.strain_measure=1.5 --set run.sample_every=0.05)

"$sim" run "$scene" --out "$out/whole" "${set_args[@]}" --quiet

# Killed once the measuring window has started (a few frames written).
. "$(dirname "$0")/kill_in_window.sh"
kill_in_window "$out/killed" "$sim" run "$scene" --out "$out/killed" "${set_args[@]}" --quiet

if "$analysis" diffusion "$out/killed/trajectory.h5" --out "$out/killed" 2>"$out/refused.txt"; then
  echo "FAIL: the analysis accepted an interrupted trajectory"; exit 1
fi
grep -q "incomplete" "$out/refused.txt" || { echo "FAIL: unexpected message: $(cat "$out/refused.txt")"; exit 1; }

"$sim" run "$scene" --out "$out/killed" "${set_args[@]}" --quiet --resume
for group in /particles /observables; do
  h5diff "$out/whole/trajectory.h5" "$out/killed/trajectory.h5" "$group" "$group"
done
echo "resumed trajectory identical to the uninterrupted one"
