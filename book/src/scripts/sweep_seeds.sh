#!/bin/sh
# Five replicates of the initial optimisation (seeds 1–5), then one line per
# run: seed, iterations to convergence, interior mean shape index and
# interior mean perimeter (µm). Run from the repository root after
# `cargo build --release`; needs jq.
set -e
for seed in 1 2 3 4 5; do
  target/release/tessera run scenarios/initial_optimization.ron \
      --seed "$seed" --out "runs/seeds/$seed" --force > /dev/null
done
echo "seed iterations shape perimeter"
for seed in 1 2 3 4 5; do
  jq -r --arg s "$seed" '.observers.shape_statistics as $o
      | [$s, .iterations, ($o["interior.shape.mean"] * 1000 | round / 1000),
         ($o["interior.perimeter.mean"] * 100 | round / 100)] | @tsv' \
      "runs/seeds/$seed/summary.json"
done
