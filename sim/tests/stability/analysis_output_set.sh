#!/usr/bin/env bash
# Whole outputs or none (issue 34, item 2): an analysis that fails or is killed while it writes
# leaves the folder's earlier outputs as they were, never new files beside old ones.
#   - `profiles` under a file-size limit (ulimit -f 2) over an earlier set: exit 2, one line of its
#     own (VTK's log folded into it), every earlier file as it was, no staging left;
#   - `diffusion` under ulimit -f 6 over an earlier set: the same;
#   - `profiles` killed part-way: the folder holds the earlier set whole, or the new one whole
#     (once the next command there has completed a commit the kill interrupted).
# usage: analysis_output_set.sh GRANULAR_ANALYSIS CONCAVE_TRAJECTORY OUTDIR
set -euo pipefail
analysis=$1 trajectory=$2 out=$3
. "$(dirname "$0")/expect_one_line.sh"
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
# The content of a folder's outputs: every file but the package's own bookkeeping.
content() { (cd "$1" && find . -type f ! -path './.granular*' | sort | xargs md5sum); }

# The earlier sets: profiles with a snapshot every 5 frames, and the layer diffusion.
"$analysis" profiles "$trajectory" --out "$out/x" --snapshot-every 5 > /dev/null
"$analysis" diffusion "$trajectory" --out "$out/x" > /dev/null 2>&1
earlier=$(content "$out/x")
# The new set, made whole elsewhere: profiles with its default snapshots.
"$analysis" profiles "$trajectory" --out "$out/new" > /dev/null
(cd "$out/new" && find . -type f ! -path './.granular*' | sort | xargs md5sum) > "$out/new.md5"

limited() { local kib=$1; shift; (ulimit -f "$kib"; exec "$@"); }
expect_one_line 2 "x/snapshots/frame_00000.vtp: VTK could not write it \(out of disk space or beyond the file-size limit: File too large\); nothing of this analysis was put in place" \
  limited 2 "$analysis" profiles "$trajectory" --out "$out/x"
[ "$(content "$out/x")" = "$earlier" ] || fail "profiles under ulimit -f 2 changed the earlier outputs"
expect_one_line 2 "cannot be written.*nothing of this analysis was put in place" \
  limited 6 "$analysis" diffusion "$trajectory" --out "$out/x"
[ "$(content "$out/x")" = "$earlier" ] || fail "diffusion under ulimit -f 6 changed the earlier outputs"
[ ! -e "$out/x/.granular-staging" ] || fail "a staging folder was left behind"

# Killed once its staging folder holds files (or, if it ended first, not killed at all).
"$analysis" profiles "$trajectory" --out "$out/x" > /dev/null &
pid=$!
for _ in $(seq 1 2000); do
  [ -n "$(ls -A "$out/x/.granular-staging" 2>/dev/null)" ] && break
  sleep 0.001
done
kill -KILL "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if [ -e "$out/x/.granular-staging/.commit" ]; then
  echo "killed after its commit journal: the next command completes the set"
  "$analysis" diffusion "$trajectory" --out "$out/x" > /dev/null 2>&1
fi
[ ! -e "$out/x/.granular-staging" ] || [ ! -e "$out/x/.granular-staging/.commit" ] || fail "the interrupted commit was not completed"
now=$(content "$out/x")
profiles_now=$(cd "$out/x" && find . -type f ! -path './.granular*' \( -name 'profiles.*' -o -name 'snapshots*' -o -path './snapshots/*' \) | sort | xargs md5sum)
if [ "$now" = "$earlier" ]; then
  echo "killed before its commit: the earlier set is whole"
elif [ "$profiles_now" = "$(cat "$out/new.md5")" ]; then
  echo "the new set is whole"
else
  fail "a mix of two sets: $(diff <(echo "$earlier") <(echo "$now") | head -5)"
fi
echo "no analysis left a half-written set beside an earlier one"
