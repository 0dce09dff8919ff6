#!/bin/sh
# A stand-in for granular-analysis in the tests of figures/run_case.cmake:
#   fake_analysis.sh profiles trajectory.h5 --out .
# writes a profiles.json whose window is not stationary, so that run_case.cmake extends the run.
echo "$*" >> analysis_calls.txt
printf '{"stationary": false, "stationarity": {"worst": "fake drift"}}\n' > profiles.json
exit 0
