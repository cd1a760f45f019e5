#!/bin/bash
# A screened point's run with only its baseline p and fate cycle changed
# (Calibration page, "Small p, short cycles"): the point's own resolved
# scenario of STAGE/RULE with `p` and `cycle` replaced, and the seed.
#
#   book/src/scripts/fate_rate_probe.sh POINT_RUN_DIR STAGE RULE P CYCLE SEED OUT_DIR
#   (e.g. runs/calibration_refine3/runs/f09c4a0c4689b413-s1 table3 area 0.00002 29 2 runs/probe15)
#
# STAGE is `table3` (the baseline compressions, `compression_<RULE>`) or
# `homeostasis` (`homeostasis_<RULE>`, at the paper's 5 × 10⁵ acceptances in
# a screen). Writes OUT_DIR/ron/<RULE>_p<P>_c<CYCLE>_s<SEED>.ron and runs it
# into OUT_DIR/out/ under the same name; book/src/scripts/probe_tau.py then
# fits and prints the compressions as C5 reads them.
set -euo pipefail
point=$1 stage=$2 rule=$3 p=$4 cycle=$5 seed=$6 out=$7
case $stage in
  table3) src="$point/table3/runs/compression_${rule}_s1" ;;
  homeostasis) src="$point/homeostasis/homeostasis_${rule}_s1" ;;
  *) echo "STAGE must be table3 or homeostasis, not $stage" >&2; exit 2 ;;
esac
[ -f "$src/scenario.resolved.ron" ] || { echo "$src/scenario.resolved.ron: no such file" >&2; exit 2; }
mkdir -p "$out/ron" "$out/out"
name="${stage}_${rule}_p${p}_c${cycle}_s${seed}"
ron="$out/ron/$name.ron"
sed -E -e "0,/ p: [0-9.eE+-]+/s// p: $p/" -e "s/ cycle: [0-9]+,/ cycle: $cycle,/" -e "s/^    seed: [0-9]+,/    seed: $seed,/" \
    "$src/scenario.resolved.ron" > "$ron"
grep -q " p: $p" "$ron" && grep -q " cycle: $cycle," "$ron" && grep -q "seed: $seed," "$ron" \
    || { echo "$ron: could not set p, cycle and seed" >&2; exit 2; }
tessera run "$ron" --out "$out/out/$name"
