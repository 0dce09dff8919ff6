#!/bin/sh
# A stand-in for granular-sim in the tests of figures/run_case.cmake:
#   fake_sim.sh run <scene> --out . --overwrite [--set k=v]...
# appends its arguments as one line to calls.txt in the working directory (the count of runs),
# writes a trajectory.h5, and exits with the code n of an argument `exit=<n>` (0 without one);
# exit 4 says on stderr that the flow has split, as granular-sim does.
rc=0
for arg in "$@"; do
  case "$arg" in
    exit=*) rc="${arg#exit=}" ;;
  esac
done
echo "$*" >> calls.txt
echo "fake trajectory" > trajectory.h5
if [ "$rc" = 4 ]; then
  echo "fake_sim: the flow has split into two solid blocks" >&2
fi
exit "$rc"
