#!/usr/bin/env python3
"""How far Table 1's logistic area rule can follow a compressing wall: a
rate model, no Monte Carlo (issue 22; book, "Calibration": "C5 against H1:
how much Table 1 amplifies death under compression").

Every cell keeps its relative deviation from the mean area, read from a
state file; the whole tissue is squeezed with the box, so at time t a cell
has area a(t)(1 + d_i) with a(t) = D(t)/N(t). Each fate cycle the expected
deaths and divisions of Table 1's logistic forms (`plugins/src/fate/common.rs`),
drawn `Sequential`, change N; transitions and the daughters' protection
are left out. Printed per p and cycle:

- the turnover of the rule at rest, (deaths + divisions) per cell and
  acceptance, against the random rule's 2p / cycle;
- N / N_start and the density share at the end of the compression (the
  density rise over the strain's own, C6's measure);
- the density's rise ratio (ρ(T) − ρ(T/2)) / (ρ(T/2) − ρ(0)), C2's measure
  applied to the density: 0 saturated, 1.5 for a tissue that loses no cell
  (the box's area falls linearly, so the density rises faster and faster).

    python3 compression_rate_model.py STATE.json [p:cycle ...] [--window T] [--loss F]

The compression is the shipped one unless told: the box loses a third of its
width (F = 1/3) over T = 5 × 10⁴ acceptances (2 nm/Iter on a 300 µm box);
the screen's compressions are T = 30000, F = 0.2.
"""
import argparse
import json
import math

T = 50_000          # acceptances of the compression window (--window)
LOSS = 1.0 / 3.0    # fraction of the box the wall removes over T (--loss)


def deviations(path):
    cells = json.load(open(path))["cells"]
    areas = [c["area"] for c in cells if not c["type"].startswith("phantom")]
    mean = sum(areas) / len(areas)
    return [a / mean - 1.0 for a in areas]


def death(p, x):
    """Table 1, form 2 (logistic): 1 / (1 + (1/p − 1)(1/p)^x)."""
    e = x * math.log(1.0 / p)
    if e > 700:
        return 0.0
    return 1.0 / (1.0 + (1.0 / p - 1.0) * math.exp(e))


def division(p, x):
    return death(p, -x)


def rates(p, dev, scale):
    """Expected deaths and divisions per cell and cycle when the mean area is
    `scale` × A_0 (A_0 = A_m, the Fixed reading at the start)."""
    d = v = 0.0
    for di in dev:
        x = scale * (1.0 + di) - 1.0
        pd = death(p, x)
        d += pd
        v += (1.0 - pd) * division(p, x)
    return d / len(dev), v / len(dev)


def compress(p, cycle, dev, window=T, loss=LOSS):
    n = 1.0
    half = None
    for k in range(1, window // cycle + 1):
        t = k * cycle
        domain = 1.0 - loss * t / window
        d, v = rates(p, dev, domain / n)
        n *= 1.0 + v - d
        if half is None and t >= window / 2:
            half = n / (1.0 - loss * t / window)
    domain = 1.0 - loss
    density = n / domain
    rise = density - 1.0
    strain_rise = 1.0 / domain - 1.0
    ratio = (density - half) / (half - 1.0) if half > 1.0 else float("nan")
    return n, rise / strain_rise, ratio


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("state")
    parser.add_argument("points", nargs="*")
    parser.add_argument("--window", type=int, default=T)
    parser.add_argument("--loss", type=float, default=LOSS)
    a = parser.parse_args()
    dev = deviations(a.state)
    sd = math.sqrt(sum(x * x for x in dev) / len(dev))
    print(f"{len(dev)} cells, sd of A/A_m: {sd:.3f}")
    points = a.points or ["0.01:5000", "0.005:2500", "0.002:1000", "0.001:500", "0.0003:150", "0.0001:50"]
    print("| p | cycle | p/cycle | turnover at rest / random's | N(T)/N_start | density share | density rise ratio |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for spec in points:
        p, cycle = spec.split(":")
        p, cycle = float(p), int(cycle)
        d, v = rates(p, dev, 1.0)
        at_rest = (d + v) / (2 * p)
        n, share, ratio = compress(p, cycle, dev, a.window, a.loss)
        print(f"| {p:g} | {cycle} | {p / cycle:.2e} | {at_rest:.2f} | {n:.3f} | {share:.2f} | {ratio:.2f} |")


if __name__ == "__main__":
    main()
