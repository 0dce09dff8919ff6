#!/usr/bin/env bash
# Truncated and incomplete HDF5 files are reported in one line naming the file, never read:
# a trajectory cut to half its size (granular-analysis diffusion and profiles), a checkpoint cut
# to half its size (granular-sim run --resume).
# usage: truncated_files.sh GRANULAR_SIM GRANULAR_ANALYSIS SCENE OUTDIR
set -euo pipefail
sim=$1 analysis=$2 scene=$3 out=$4
. "$(dirname "$0")/expect_one_line.sh"
rm -rf "$out"
mkdir -p "$out"
set_args=(--set cell.size=[6,6,6] --set run.strain_compress=0.2 --set run.strain_prepare=0.1
          --set run.strain_measure=0.5 --set run.sample_every=0.05)
"$sim" run "$scene" --out "$out/run" "${set_args[@]}" --quiet >/dev/null

cp "$out/run/trajectory.h5" "$out/cut.h5"
truncate -s $(( $(stat -c %s "$out/cut.h5") / 2 )) "$out/cut.h5"
expect_one_line 2 "cut.h5: .*(not an HDF5 file|cannot be opened)" "$analysis" diffusion "$out/cut.h5" --out "$out/a"
expect_one_line 2 "cut.h5: .*(not an HDF5 file|cannot be opened)" "$analysis" profiles "$out/cut.h5" --out "$out/a"
[ ! -e "$out/a/diffusion.json" ] && [ ! -e "$out/a/profiles.json" ] || { echo "FAIL: output written"; exit 1; }

cp -r "$out/run" "$out/resume"
# As a run killed before its first frame: a checkpoint and no trajectory, here cut in half.
rm "$out/resume/trajectory.h5"
truncate -s $(( $(stat -c %s "$out/resume/checkpoint.h5") / 2 )) "$out/resume/checkpoint.h5"
expect_one_line 2 "resume/checkpoint.h5: cannot resume, the checkpoint is unreadable" \
  "$sim" run "$scene" --out "$out/resume" "${set_args[@]}" --quiet --resume
echo "truncated files reported"
