#!/usr/bin/env bash
# --threads auto and the thread count of a resumed run:
#  1. auto prints the count it chose with the step times behind it, and the trajectory records
#     both (/parameters/threads, /parameters/threads_choice);
#  2. a run made on 2 threads and killed is refused by --resume --threads 1 (one line naming the
#     counts, exit 2, the checkpoint untouched), and continued by --resume --threads auto on the
#     checkpoint's 2 threads, ending bit for bit as the uninterrupted 2-thread run.
#     (granular-trajectory-compare: the same datasets, shapes, frames and bytes).
# usage: threads_auto.sh GRANULAR_SIM SCENE OUTDIR GRANULAR_TRAJECTORY_COMPARE
set -euo pipefail
sim=$1 scene=$2 out=$3 compare=$4
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
attr() {  # attribute of /parameters, as h5dump prints its value
  h5dump -a "/parameters/$2" "$1" | sed -nE 's/^ *\(0\): (.*)$/\1/p' | tr -d '"'
}
set_args=(--set cell.size=[8,8,8] --set run.strain_compress=0.2 --set run.strain_prepare=0.3
          --set run.strain_measure=1.5 --set run.sample_every=0.05 --quiet)

# 1. The choice, printed and recorded.
"$sim" run "$scene" --out "$out/auto" "${set_args[@]}" --threads auto > "$out/auto.txt"
line=$(grep -E '^threads auto: [0-9]+ \(' "$out/auto.txt") || fail "no 'threads auto: K (...)' line: $(cat "$out/auto.txt")"
chosen=$(sed -nE 's/^threads auto: ([0-9]+) .*/\1/p' <<< "$line")
[[ $line == *" us on 1"* ]] || [[ $line == *"core available"* ]] || fail "the line gives no step times: $line"
[[ $(attr "$out/auto/trajectory.h5" threads) == "$chosen" ]] || fail "/parameters/threads is not the chosen $chosen"
[[ "auto: $(attr "$out/auto/trajectory.h5" threads_choice | sed 's/^auto: //')" == "${line#threads }" ]] \
  || fail "/parameters/threads_choice is not the printed reason"
grep -q "threads=$chosen " "$out/auto.txt" || fail "the timing lines do not name threads=$chosen"
echo "auto chose $chosen: $line"

# 2. Resume keeps the run's count.
"$sim" run "$scene" --out "$out/whole" "${set_args[@]}" --threads 2 > "$out/whole.txt"
. "$(dirname "$0")/kill_in_window.sh"
kill_in_window "$out/killed" "$sim" run "$scene" --out "$out/killed" "${set_args[@]}" --threads 2 --checkpoint-every 0
before=$(md5sum < "$out/killed/checkpoint.h5")
status=0
"$sim" run "$scene" --out "$out/killed" "${set_args[@]}" --threads 1 --resume 2> "$out/refused.txt" || status=$?
[[ $status == 2 ]] || fail "--resume --threads 1 of a 2-thread run exited with $status, not 2"
[[ $(wc -l < "$out/refused.txt") == 1 ]] || fail "more than one line: $(cat "$out/refused.txt")"
grep -q -- "--threads 1: the run in .* was made with --threads 2; resume needs the same count" "$out/refused.txt" \
  || fail "unexpected message: $(cat "$out/refused.txt")"
[[ $(md5sum < "$out/killed/checkpoint.h5") == "$before" ]] || fail "the refused resume changed the checkpoint"
"$sim" run "$scene" --out "$out/killed" "${set_args[@]}" --threads auto --resume > "$out/resumed.txt"
grep -q "^threads=2\|threads=2 " "$out/resumed.txt" || fail "the resumed run did not run on 2 threads: $(cat "$out/resumed.txt")"
"$compare" "$out/whole/trajectory.h5" "$out/killed/trajectory.h5" || fail "the resumed trajectory differs"
echo "resumed on the checkpoint's 2 threads, identical to the uninterrupted run"
