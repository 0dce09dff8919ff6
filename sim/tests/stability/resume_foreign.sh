#!/usr/bin/env bash
# A resume continues its own run or nothing (issue 34, item 3): `--resume` on a missing or empty
# folder is refused (not started fresh); a trajectory of another run beside a killed run's
# checkpoint (another seed, another cell and so N) is refused in one line before anything is
# written to it (its frames and bytes as they were); a damaged checkpoint is refused.
# usage: resume_foreign.sh GRANULAR_SIM SCENE OUTDIR
set -euo pipefail
sim=$1 scene=$2 out=$3
. "$(dirname "$0")/expect_one_line.sh"
. "$(dirname "$0")/../kill_in_window.sh"
rm -rf "$out"
mkdir -p "$out/empty"
fail() { echo "FAIL: $*"; exit 1; }
short=(--set run.strain_compress=0.2 --set run.strain_prepare=0.2 --set run.strain_measure=1.5
       --set run.sample_every=0.05 --quiet --checkpoint-every 0)

expect_one_line 2 "--resume: .*missing holds no run to continue \(no checkpoint.h5\); start the run without --resume" \
  "$sim" run "$scene" --out "$out/missing" --set cell.size=[6,6,6] "${short[@]}" --resume
[ ! -e "$out/missing" ] || fail "--resume created the folder it refused"
expect_one_line 2 "--resume: .*empty holds no run to continue" \
  "$sim" run "$scene" --out "$out/empty" --set cell.size=[6,6,6] "${short[@]}" --resume
[ -z "$(ls -A "$out/empty")" ] || fail "--resume wrote into the empty folder it refused"

# Three killed runs: the one to continue, one of another seed, one of another cell.
kill_in_window "$out/own" "$sim" run "$scene" --out "$out/own" --set cell.size=[6,6,6] "${short[@]}" > /dev/null
kill_in_window "$out/seed" "$sim" run "$scene" --out "$out/seed" --set cell.size=[6,6,6] --set particles.seed=2 \
  "${short[@]}" > /dev/null
kill_in_window "$out/cell" "$sim" run "$scene" --out "$out/cell" --set cell.size=[7,7,7] "${short[@]}" > /dev/null
frames() { h5ls "$1/particles/all/position/value" | sed -n 's/.*Dataset {\([0-9]*\)\/.*/\1/p'; }
for other in seed cell; do
  cp -r "$out/own" "$out/with_$other"
  cp "$out/$other/trajectory.h5" "$out/with_$other/trajectory.h5"
  before=$(md5sum < "$out/with_$other/trajectory.h5") count=$(frames "$out/with_$other/trajectory.h5")
  expect_one_line 2 "with_$other/trajectory.h5: cannot resume: .*; it is not the trajectory the checkpoint continues" \
    "$sim" run "$scene" --out "$out/with_$other" --set cell.size=[6,6,6] "${short[@]}" --resume
  [ "$(md5sum < "$out/with_$other/trajectory.h5")" = "$before" ] || fail "the refused resume changed the foreign trajectory"
  [ "$(frames "$out/with_$other/trajectory.h5")" = "$count" ] || fail "the refused resume truncated the foreign trajectory"
done

# A checkpoint cut short of its end: refused, the run's files as they were.
cp -r "$out/own" "$out/cut"
truncate -s $(( $(stat -c %s "$out/cut/checkpoint.h5") - 4096 )) "$out/cut/checkpoint.h5"
expect_one_line 2 "cut/checkpoint.h5: cannot resume, the checkpoint is unreadable" \
  "$sim" run "$scene" --out "$out/cut" --set cell.size=[6,6,6] "${short[@]}" --resume
echo "resume refused without a run, with another run's trajectory and with a damaged checkpoint"
