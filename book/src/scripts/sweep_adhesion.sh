#!/bin/sh
# The initial optimisation at five adhesion strengths γ (ε/µm): each run
# gets its own edited copy of the shipped scenario, then one line per run:
# γ, iterations to convergence, acceptance ratio, interior mean shape index
# and interior mean perimeter (µm). Run from the repository root after
# `cargo build --release`; needs jq.
set -e
mkdir -p runs/adhesion
for g in 16 20 24 28 32; do
  sed "s/adhesion: [0-9.]*/adhesion: $g.0/" scenarios/initial_optimization.ron \
      > "runs/adhesion/adhesion_$g.ron"
  target/release/tessera run "runs/adhesion/adhesion_$g.ron" \
      --out "runs/adhesion/$g" --force > /dev/null
done
echo "gamma iterations acceptance shape perimeter"
for g in 16 20 24 28 32; do
  jq -r --arg g "$g" '.observers.shape_statistics as $o
      | [$g, .iterations, (.acceptances / .iterations * 1000 | round / 1000),
         ($o["interior.shape.mean"] * 1000 | round / 1000),
         ($o["interior.perimeter.mean"] * 100 | round / 100)] | @tsv' \
      "runs/adhesion/$g/summary.json"
done
