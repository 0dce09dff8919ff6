#!/usr/bin/env bash
# Homogeneous shear near and above phi_c = 0.587 in a 6 d cell: the run completes (no NaN, no
# instability stop), its stresses are finite and bounded, and the regime line printed at the end
# carries the expected label. With a second shear rate the pressure must be rate-independent
# (within 20 %) where the label is "quasi-static or jammed", Bagnold-like (p ~ gdot^2, ratio
# within 20 % of 4 for a factor 2 in gdot) where it is "inertial".
# usage: jammed.sh GRANULAR_SIM SCENE OUTDIR PHI LABEL [GDOT2]
set -euo pipefail
sim=$1 scene=$2 out=$3 phi=$4 label=$5 gdot2=${6:-}
rm -rf "$out"
regime_line() {  # gdot dir
  "$sim" run "$scene" --out "$2" --quiet --set cell.size=[6,6,6] --set run.strain_compress=0.3 \
    --set run.strain_prepare=0.5 --set run.strain_measure=1 --set particles.phi="$phi" --set flow.shear_rate="$1" \
    | grep '^regime '
}
value() { printf '%s\n' "$1" | tr ' ' '\n' | sed -n "s/^$2=//p"; }
line=$(regime_line 1e-3 "$out/a")
echo "$line"
case "$line" in *nan*|*inf*) echo "FAIL: non-finite value"; exit 1 ;; esac
[ "${line##*label=}" = "\"$label\"" ] || { echo "FAIL: label is not \"$label\""; exit 1; }
p=$(value "$line" p_d_over_kn)
overlap=$(value "$line" max_overlap)
awk -v p="$p" -v o="$overlap" 'BEGIN { exit !(p > 0 && p < 0.05 && o < 0.1) }' \
  || { echo "FAIL: p d/k_n = $p not in (0, 0.05) or max overlap $overlap >= 0.1"; exit 1; }
if [ -n "$gdot2" ]; then
  line2=$(regime_line "$gdot2" "$out/b")
  echo "$line2"
  ratio=$(awk -v a="$p" -v b="$(value "$line2" p_d_over_kn)" 'BEGIN { printf "%.4g", a / b }')
  expected=$(awk -v g="$gdot2" -v l="$label" 'BEGIN { printf "%.4g", l == "inertial" ? (1e-3 / g)^2 : 1 }')
  echo "pressure ratio gdot = 1e-3 over gdot = $gdot2: $ratio (expected $expected for \"$label\")"
  awk -v r="$ratio" -v e="$expected" 'BEGIN { exit !(r > 0.8 * e && r < 1.2 * e) }' || { echo "FAIL: ratio"; exit 1; }
fi
echo "phi = $phi: $label"
