#!/usr/bin/env bash
# export-lammps replaces an existing deck only when asked (issue 34, item 5): a second export into
# a folder holding a deck is refused in one line (exit 2) and the deck stays as it was; with
# --overwrite the new deck replaces both files together.
# usage: export_existing_deck.sh GRANULAR_SIM SCENE OUTDIR
set -euo pipefail
sim=$1 scene=$2 out=$3
. "$(dirname "$0")/expect_one_line.sh"
rm -rf "$out"
fail() { echo "FAIL: $*"; exit 1; }
small=(--set cell.size=[6,6,6] --set run.strain_prepare=1 --set run.strain_measure=1)
"$sim" export-lammps "$scene" --out "$out" "${small[@]}" > /dev/null
before=$(cat "$out/in.lammps" "$out/data.lammps" | md5sum)
expect_one_line 2 "holds a LAMMPS deck \(in.lammps\); choose another --out or pass --overwrite" \
  "$sim" export-lammps "$scene" --out "$out" "${small[@]}" --set particles.seed=2
[ "$(cat "$out/in.lammps" "$out/data.lammps" | md5sum)" = "$before" ] || fail "the refused export changed the deck"
"$sim" export-lammps "$scene" --out "$out" "${small[@]}" --set particles.seed=2 --overwrite > /dev/null
grep -q "^# seed: 2$" "$out/in.lammps" || fail "--overwrite did not replace in.lammps"
grep -q "seed 2)" "$out/data.lammps" || fail "--overwrite did not replace data.lammps"
echo "an existing deck is refused without --overwrite and replaced whole with it"
