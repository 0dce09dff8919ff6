#!/usr/bin/env bash
# A folder that holds a run is never replaced by accident:
#   - a finished run: a second `run` refuses in one line (exit 2), the trajectory is untouched;
#   - an unfinished run (killed): `run` refuses and names --resume and --overwrite;
#   - --overwrite killed before its first frame: the old trajectory is still the old one;
#   - --overwrite run to the end: the new run (another seed) replaces the old one, and nothing
#     of the temporary files is left.
# usage: run_folder.sh GRANULAR_SIM SCENE OUTDIR
set -euo pipefail
sim=$1 scene=$2 out=$3
. "$(dirname "$0")/stability/expect_one_line.sh"
rm -rf "$out"
mkdir -p "$out"
short=(--set cell.size=[6,6,6] --set run.strain_compress=0.2 --set run.strain_prepare=0.2
       --set run.strain_measure=0.3 --set run.sample_every=0.05)
seed_of() { h5dump -a /parameters/seed "$1" | sed -n 's/^ *(0): *//p'; }

"$sim" run "$scene" --out "$out/a" "${short[@]}" --quiet >/dev/null
sum=$(md5sum < "$out/a/trajectory.h5")
expect_one_line 2 "holds a finished run \(trajectory.h5 complete, seed 1\); choose another --out or pass --overwrite" \
  "$sim" run "$scene" --out "$out/a" "${short[@]}" --quiet --set particles.seed=2
[ "$(md5sum < "$out/a/trajectory.h5")" = "$sum" ] || { echo "FAIL: the finished run was touched"; exit 1; }

# --overwrite with a long preparation, killed before its first frame: the old files stay.
"$sim" run "$scene" --out "$out/a" --quiet --overwrite --set cell.size=[6,6,6] \
  --set run.strain_prepare=50 --set particles.seed=3 &
pid=$!
for _ in $(seq 1 500); do [ -f "$out/a/checkpoint.h5.new" ] && break; sleep 0.01; done
kill -KILL "$pid"; wait "$pid" 2>/dev/null || true
[ "$(md5sum < "$out/a/trajectory.h5")" = "$sum" ] || { echo "FAIL: --overwrite replaced the run before its first frame"; exit 1; }
[ "$(seed_of "$out/a/trajectory.h5")" = "1" ] || { echo "FAIL: the old trajectory lost its seed"; exit 1; }

# --overwrite to the end: the new run replaces the old one.
"$sim" run "$scene" --out "$out/a" "${short[@]}" --quiet --overwrite --set particles.seed=2 >/dev/null
[ "$(seed_of "$out/a/trajectory.h5")" = "2" ] || { echo "FAIL: --overwrite did not replace the run"; exit 1; }
if ls "$out/a"/*.new >/dev/null 2>&1; then echo "FAIL: temporary files left: $(ls "$out/a")"; exit 1; fi

# An unfinished run (killed in its measuring window).
"$sim" run "$scene" --out "$out/b" --quiet --set cell.size=[6,6,6] --set run.strain_prepare=0.2 \
  --set run.strain_measure=50 --set run.sample_every=0.05 &
pid=$!
for _ in $(seq 1 1000); do [ -f "$out/b/trajectory.h5" ] && break; sleep 0.01; done
sleep 0.2
kill -KILL "$pid"; wait "$pid" 2>/dev/null || true
expect_one_line 2 "holds an unfinished run \(trajectory.h5 incomplete, seed 1\); continue it with --resume or replace it with --overwrite" \
  "$sim" run "$scene" --out "$out/b" "${short[@]}" --quiet
expect_one_line 2 "--resume and --overwrite exclude each other" \
  "$sim" run "$scene" --out "$out/b" "${short[@]}" --quiet --resume --overwrite
echo "finished and unfinished runs refused, --overwrite replaces only after the first frame"
