#!/usr/bin/env python3
"""τ_r of compression runs as claim C5 reads it (Calibration page, "Small p,
short cycles"): the Maxwell fit's τ_r where it is finite, accepted or not,
else the τ_r the energy trace's rise ratio r gives under the Maxwell form,
T / (2 ln(1/(√(1 + r) − 1))) (0 for r ≤ 0, ∞ for r ≥ 3), as
`campaign/src/claims/compression.rs` does (per run here; the campaign takes
the replicates' mean first). Homeostasis runs get N/N_start's range instead.

    python3 probe_tau.py RUN_DIR...

Each compression is fitted into RUN_DIR/fit (`tessera fit timeseries.csv
--x acceptances --y energy_change --strain-rate 2 --energy-unit-pn-nm 2e6`)
unless that exists. The energy unit is the campaign's (1 ε = 2 × 10⁶ pN·nm):
the acceptance test compares each interval with its coefficient's power of
ten, so whether a fit is accepted depends on the unit, and only this one
gives the campaign's verdicts (Table 3, C1).
"""
import csv
import json
import math
import os
import subprocess
import sys


def rows_of(run):
    return list(csv.DictReader(open(os.path.join(run, "timeseries.csv"))))


def value_at(rows, column, t):
    """The last sample at or before `t` acceptances, as the campaign's
    `at_acceptances` (`campaign/src/reproduce/execute.rs`) takes it."""
    before = [r for r in rows if float(r["acceptances"]) <= t]
    return float(before[-1][column])


def tau_from_rise(r, window):
    if r <= 0:
        return 0.0
    if r >= 3:
        return math.inf
    return window / (2 * math.log(1 / (math.sqrt(1 + r) - 1)))


def compression(run, rows):
    fit = os.path.join(run, "fit")
    if not os.path.exists(os.path.join(fit, "fit.json")):
        subprocess.run(
            ["tessera", "fit", os.path.join(run, "timeseries.csv"), "--x", "acceptances",
             "--y", "energy_change", "--strain-rate", "2", "--energy-unit-pn-nm", "2e6",
             "--out", fit],
            check=True, capture_output=True)
    maxwell = json.load(open(os.path.join(fit, "fit.json")))[0]
    t = float(rows[-1]["acceptances"])
    e0, eh, et = (value_at(rows, "energy_change", x) for x in (0, t / 2, t))
    r = (et - eh) / (eh - e0)
    fitted = maxwell["tau_r"]["value"]
    finite = isinstance(fitted, (int, float)) and math.isfinite(fitted)  # ∞ is written as null
    tau = fitted if finite else tau_from_rise(r, t)
    n = float(rows[-1]["n_cells"]) / float(rows[0]["n_cells"])
    how = "rise ratio" if not finite else (
        "Maxwell fit" if maxwell["accepted"] else "Maxwell fit, rejected")
    return f"compression: N/N_start {n:.3f} at the end, rise ratio {r:.2f}, τ_r {tau:.0f} Iter ({how})"


def homeostasis(rows):
    n0 = float(rows[0]["n_cells"])
    n = [float(r["n_cells"]) / n0 for r in rows]
    last = rows[-1]
    return (f"homeostasis: N/N_start {min(n):.3f}–{max(n):.3f}, {last['deaths']} deaths, "
            f"{last['divisions']} divisions over {float(last['acceptances']):.0f} acceptances")


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for run in sys.argv[1:]:
        rows = rows_of(run)
        kind = compression(run, rows) if "energy_change" in rows[0] else homeostasis(rows)
        print(f"{os.path.basename(run.rstrip('/'))}: {kind}")


if __name__ == "__main__":
    main()
