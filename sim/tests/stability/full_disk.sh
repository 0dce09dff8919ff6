#!/usr/bin/env bash
# A full disk or a file-size limit in the middle of a run: the engine stops with one line naming
# the file, what it was writing and the space the rest of the run needs (exit 5), the folder keeps
# the last complete checkpoint and the trajectory up to its last flushed frame, and --resume once
# the space is there ends with the trajectory of an uninterrupted run (granular-trajectory-compare:
# the same datasets, shapes, frames and bytes).
# The analysis and import-lammps on a full disk leave no half-written output.
#
# usage: full_disk.sh CASE GRANULAR_SIM GRANULAR_ANALYSIS SCENE OUTDIR IMPORT_DATA GRANULAR_TRAJECTORY_COMPARE
#   CASE frame       the file-size limit (ulimit -f) reached by the trajectory at a frame
#        last_frame  the same at the last frame of the window (the limit found by bisection)
#        checkpoint  a small tmpfs that fills up: the checkpoint is the first write that cannot
#                    fit (needs root to mount; skipped with exit 77 otherwise)
#        analysis    granular-analysis diffusion under a file-size limit: no diffusion.json
#        import      granular-analysis import-lammps under a file-size limit: no trajectory.h5
#        export      granular-sim export-lammps under a file-size limit: exit 5, no deck
set -euo pipefail
case=$1 sim=$2 analysis=$3 scene=$4 out=$5 import_data=$6 compare=$7
rm -rf "$out"
mkdir -p "$out"
set_args=(--set cell.size=[6,6,6] --set run.strain_compress=0.2 --set run.strain_prepare=0.3
          --set run.strain_measure=2 --set run.sample_every=0.05)
fail() { echo "FAIL: $*"; exit 1; }

# frames of a trajectory and of a checkpoint
traj_frames() { h5ls "$1/particles/all/position/value" | sed -n 's/.*Dataset {\([0-9]*\)\/.*/\1/p'; }
ckpt_frames() { h5dump -a /frames "$1" | sed -n 's/^ *(0): \([0-9]*\).*/\1/p'; }

# A run that stopped on a write: exit 5, one line, and a folder that can be resumed.
check_stopped() {
  local dir=$1 rc=$2 err=$3 expect=$4
  [ "$rc" = 5 ] || fail "exit $rc, expected 5: $(cat "$err")"
  [ "$(wc -l < "$err")" = 1 ] || fail "more than one line: $(cat "$err")"
  grep -q "cannot write $expect" "$err" || fail "expected 'cannot write $expect': $(cat "$err")"
  grep -q "the rest of the run (.* frames) needs about .*continue with --resume" "$err" ||
    fail "no space estimate: $(cat "$err")"
  [ ! -e "$dir/checkpoint.h5.tmp" ] || fail "checkpoint.h5.tmp left behind"
  if [ -e "$dir/checkpoint.h5" ]; then
    h5ls "$dir/checkpoint.h5" | grep -q radius || fail "the checkpoint left is not complete"
    if [ -e "$dir/trajectory.h5" ]; then
      local t c
      t=$(traj_frames "$dir/trajectory.h5")
      c=$(ckpt_frames "$dir/checkpoint.h5")
      [ -n "$t" ] && [ -n "$c" ] || fail "cannot read the frame counts"
      [ "$c" -le "$t" ] || fail "the checkpoint counts $c frames, the trajectory holds $t"
      echo "stopped with $t frames in the trajectory, checkpoint at $c"
    fi
  fi
  echo "stopped: $(cat "$err")"
}

resume_and_compare() {
  local dir=$1
  "$sim" run "$scene" --out "$dir" "${set_args[@]}" --quiet --resume > /dev/null
  "$compare" "$out/whole/trajectory.h5" "$dir/trajectory.h5" ||
    fail "the resumed trajectory differs from the uninterrupted one"
  echo "resumed trajectory identical to the uninterrupted one"
}

# A run under a file-size limit of $1 KiB; prints the exit status.
run_limited() {
  local dir=$1 kib=$2
  rm -rf "$dir"
  set +e
  (ulimit -f "$kib"; exec "$sim" run "$scene" --out "$dir" "${set_args[@]}" --quiet) > /dev/null 2> "$dir.err"
  local rc=$?
  set -e
  echo "$rc"
}

case $case in
  frame|last_frame)
    "$sim" run "$scene" --out "$out/whole" "${set_args[@]}" --quiet > /dev/null
    total=$(traj_frames "$out/whole/trajectory.h5")
    size_kib=$(( $(stat -c %s "$out/whole/trajectory.h5") / 1024 ))
    if [ "$case" = frame ]; then
      limit=$(( size_kib * 6 / 10 ))
    else
      # The largest limit that still stops the run: the last frame is the one refused.
      lo=$(( size_kib / 2 )) hi=$(( size_kib + 256 ))
      while [ $(( hi - lo )) -gt 1 ]; do
        mid=$(( (lo + hi) / 2 ))
        if [ "$(run_limited "$out/probe" "$mid")" = 5 ]; then lo=$mid; else hi=$mid; fi
      done
      limit=$lo
    fi
    rc=$(run_limited "$out/limited" "$limit")
    check_stopped "$out/limited" "$rc" "$out/limited.err" "frame"
    if [ "$case" = last_frame ]; then
      grep -q "cannot write frame $total:" "$out/limited.err" ||
        fail "the limit of $limit KiB did not stop the run at its last frame ($total): $(cat "$out/limited.err")"
    fi
    resume_and_compare "$out/limited"
    ;;
  checkpoint)
    if [ "$(id -u)" != 0 ]; then echo "skipped: mounting a tmpfs needs root"; exit 77; fi
    "$sim" run "$scene" --out "$out/whole" "${set_args[@]}" --quiet > /dev/null
    size=$(stat -c %s "$out/whole/trajectory.h5")
    mnt="$out/tmpfs"
    mkdir -p "$mnt"
    # Room for about half the trajectory besides the checkpoint.
    mount -t tmpfs -o size=$(( size / 2 + 400 * 1024 )) tmpfs "$mnt" || { echo "skipped: cannot mount a tmpfs"; exit 77; }
    trap 'umount "$mnt" 2>/dev/null || true' EXIT
    set +e
    "$sim" run "$scene" --out "$mnt/run" "${set_args[@]}" --quiet --checkpoint-every 0 > /dev/null 2> "$out/tmpfs.err"
    rc=$?
    set -e
    check_stopped "$mnt/run" "$rc" "$out/tmpfs.err" "the checkpoint"
    # More room: the same command with --resume continues.
    mount -o remount,size=$(( 4 * size + 1024 * 1024 )) "$mnt"
    resume_and_compare "$mnt/run"
    ;;
  analysis)
    # A window long enough for the fit (12 strain).
    set_args+=(--set run.strain_measure=12 --set run.sample_every=0.1)
    "$sim" run "$scene" --out "$out/whole" "${set_args[@]}" --quiet > /dev/null
    set +e
    (ulimit -f 1; exec "$analysis" diffusion "$out/whole/trajectory.h5" --out "$out/analysis") 2> "$out/analysis.err"
    rc=$?
    set -e
    [ "$rc" != 0 ] || fail "the analysis succeeded under a 1 KiB file-size limit"
    [ "$(wc -l < "$out/analysis.err")" = 1 ] || fail "more than one line: $(cat "$out/analysis.err")"
    [ ! -e "$out/analysis/diffusion.json" ] || fail "diffusion.json written under the limit"
    ! ls "$out/analysis" 2>/dev/null | grep -q '\.tmp$' || fail "a .tmp file left behind"
    echo "refused (exit $rc): $(cat "$out/analysis.err")"
    "$analysis" diffusion "$out/whole/trajectory.h5" --out "$out/analysis" > /dev/null
    [ -s "$out/analysis/diffusion.json" ] || fail "no diffusion.json once the limit is lifted"
    ;;
  import)
    set +e
    (ulimit -f 1; exec "$analysis" import-lammps "$import_data/tiny.dump" --stress "$import_data/tiny_stress.txt" \
       --deck "$import_data/tiny_deck.lmp" --out "$out/import") 2> "$out/import.err"
    rc=$?
    set -e
    [ "$rc" != 0 ] || fail "import-lammps succeeded under a 1 KiB file-size limit"
    [ "$(wc -l < "$out/import.err")" = 1 ] || fail "more than one line: $(cat "$out/import.err")"
    [ ! -e "$out/import/trajectory.h5" ] || fail "trajectory.h5 written under the limit"
    [ ! -e "$out/import/trajectory.h5.importing" ] || fail "trajectory.h5.importing left behind"
    echo "refused (exit $rc): $(cat "$out/import.err")"
    ;;
  export)
    set +e
    (ulimit -f 1; exec "$sim" export-lammps "$scene" --out "$out/deck" "${set_args[@]}") > /dev/null 2> "$out/export.err"
    rc=$?
    set -e
    [ "$rc" = 5 ] || fail "exit $rc, expected 5: $(cat "$out/export.err")"
    [ "$(wc -l < "$out/export.err")" = 1 ] || fail "more than one line: $(cat "$out/export.err")"
    ! ls "$out/deck" 2>/dev/null | grep -q . || fail "files left in the deck folder: $(ls "$out/deck")"
    echo "refused (exit 5): $(cat "$out/export.err")"
    "$sim" export-lammps "$scene" --out "$out/deck" "${set_args[@]}" > /dev/null
    [ -s "$out/deck/in.lammps" ] && [ -s "$out/deck/data.lammps" ] || fail "no deck once the limit is lifted"
    ;;
  *) fail "unknown case $case" ;;
esac
