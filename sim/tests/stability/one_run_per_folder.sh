#!/usr/bin/env bash
# One run per folder (issue 34, item 1). While a run holds its folder, a second `run` (plain,
# --resume, --overwrite), an analysis writing there and export-lammps into it are refused in one
# line naming the holder's pid and command, exit 2; the first run then ends exactly as an
# uninterrupted one. The advice "killed before its first frame; continue it with --resume" is
# given only once no process holds the folder. (The holder is stopped with SIGSTOP while the
# others knock, so that nothing depends on timing.)
# usage: one_run_per_folder.sh GRANULAR_SIM GRANULAR_ANALYSIS SCENE OUTDIR GRANULAR_TRAJECTORY_COMPARE
set -euo pipefail
sim=$1 analysis=$2 scene=$3 out=$4 compare=$5
. "$(dirname "$0")/expect_one_line.sh"
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
pid=""
# A stopped holder left behind by a failing check is ended (by its pid).
trap '[ -z "$pid" ] || kill -KILL "$pid" 2>/dev/null || true' EXIT
short=(--set cell.size=[6,6,6] --set run.strain_compress=0.2 --set run.strain_prepare=0.2
       --set run.strain_measure=0.5 --set run.sample_every=0.05)
"$sim" run "$scene" --out "$out/whole" "${short[@]}" --quiet > /dev/null

# Waits until the process $1 has taken the lock of folder $2 (or, were there no lock, has
# written its first checkpoint there), then stops it there.
hold() {
  for _ in $(seq 1 2000); do
    if grep -q "^pid $1 " "$2/.granular.lock" 2>/dev/null || [ -f "$2/checkpoint.h5" ]; then
      kill -STOP "$1"
      return
    fi
    sleep 0.005
  done
  fail "process $1 never took the folder $2"
}

"$sim" run "$scene" --out "$out/a" "${short[@]}" --quiet > /dev/null &
pid=$!
hold "$pid" "$out/a"
busy="a: in use by another process \(pid $pid: [^)]*granular-sim run [^)]*--out [^)]*/a "
expect_one_line 2 "$busy" "$sim" run "$scene" --out "$out/a" "${short[@]}" --quiet
expect_one_line 2 "$busy" "$sim" run "$scene" --out "$out/a" "${short[@]}" --quiet --resume
expect_one_line 2 "$busy" "$sim" run "$scene" --out "$out/a" "${short[@]}" --quiet --overwrite
expect_one_line 2 "$busy" "$analysis" diffusion "$out/whole/trajectory.h5" --out "$out/a"
expect_one_line 2 "$busy" "$sim" export-lammps "$scene" --out "$out/a" "${short[@]}"
kill -CONT "$pid"
wait "$pid" || fail "the run that held the folder exited with $?"
pid=""
"$compare" "$out/whole/trajectory.h5" "$out/a/trajectory.h5" || fail "the run that held the folder was disturbed"
[ ! -e "$out/a/.granular.lock" ] || fail "the lock file stays after the run"

# A run killed in its preparation: while it is alive its folder is refused as in use, once it
# is gone the folder is a run killed before its first frame, to be continued with --resume.
"$sim" run "$scene" --out "$out/b" --quiet --set cell.size=[6,6,6] --set run.strain_prepare=50 \
  --checkpoint-every 0 > /dev/null &
pid=$!
for _ in $(seq 1 1000); do [ -f "$out/b/checkpoint.h5" ] && break; sleep 0.005; done
hold "$pid" "$out/b"
expect_one_line 2 "b: in use by another process \(pid $pid" "$sim" run "$scene" --out "$out/b" --quiet
kill -KILL "$pid"
wait "$pid" 2>/dev/null || true
pid=""
expect_one_line 2 "holds an unfinished run \(checkpoint.h5 of a run killed before its first frame\); continue it with --resume" \
  "$sim" run "$scene" --out "$out/b" --quiet
echo "a folder in use refused to every other command; the advice to resume given once it is free"
