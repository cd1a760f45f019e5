#!/bin/bash
# A screened point's homeostasis run at the paper's length (Calibration page,
# "H1 over the paper's length against C5"): the screen's own resolved
# scenario with max_acceptances 15 000 -> 500 000 and nothing else changed.
#
#   book/src/scripts/full_length_homeostasis.sh SWEEP_DIR POINT RULE OUT_DIR
#   (e.g. runs/calibration_screen 35c3272e shape runs/h1full)
#
# Writes OUT_DIR/ron/<point>_<rule>_s1.ron and runs it into OUT_DIR/out/<point>_<rule>_s1.
# Then book/src/scripts/full_length_table.py OUT_DIR prints the page's table.
set -euo pipefail
sweep=$1 point=$2 rule=$3 out=$4
src=$(ls -d "$sweep"/runs/"$point"*-s1/homeostasis/homeostasis_"$rule"_s1 | head -1)
mkdir -p "$out/ron" "$out/out"
ron="$out/ron/${point}_${rule}_s1.ron"
sed -e 's/max_acceptances: Some(15000)/max_acceptances: Some(500000)/' "$src/scenario.resolved.ron" > "$ron"
grep -q "max_acceptances: Some(500000)" "$ron" || { echo "$src: not a 15 000-acceptance screen run" >&2; exit 2; }
tessera run "$ron" --out "$out/out/${point}_${rule}_s1"
