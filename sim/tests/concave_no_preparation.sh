#!/usr/bin/env bash
# A concave run continued from initial.from has no compression and no homogeneous phase, so its
# first frame's stresses (interval averages) need a step of preparation before the window:
#   - run.strain_prepare = 0 is refused in one line naming the key and the allowed range (exit 2);
#   - with one sampling interval of preparation the first frame's stresses are finite.
# usage: concave_no_preparation.sh GRANULAR_SIM HOMOGENEOUS_SCENE CONCAVE_SCENE OUTDIR
set -euo pipefail
sim=$1 hom=$2 concave=$3 out=$4
. "$(dirname "$0")/stability/expect_one_line.sh"
rm -rf "$out"
mkdir -p "$out"
"$sim" run "$hom" --out "$out/init" --quiet --set cell.size=[6,6,12] --set run.strain_compress=0.2 \
  --set run.strain_prepare=0.2 --set run.strain_measure=0.1 --set run.sample_every=0.1 >/dev/null
from=(--set cell.size=[6,6,12] --set "initial.from=\"$out/init/trajectory.h5\"" --set run.strain_measure=0.1
      --set run.sample_every=0.05)
expect_one_line 2 "run\.strain_prepare = 0 is 0 timesteps: .*allowed: run\.strain_prepare >= " \
  "$sim" run "$concave" --out "$out/none" --quiet "${from[@]}" --set run.strain_prepare=0
"$sim" run "$concave" --out "$out/one" --quiet "${from[@]}" --set run.strain_prepare=0.05 >/dev/null
first=$(h5dump -d /observables/stress_contact/value -s 0,0,0 -c 1,3,3 "$out/one/trajectory.h5")
if printf '%s\n' "$first" | grep -qi nan; then
  echo "FAIL: the first frame's contact stress holds NaN with one sampling interval of preparation"
  printf '%s\n' "$first"
  exit 1
fi
echo "ok: the first frame's contact stress is finite"
