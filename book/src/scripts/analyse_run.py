"""Analyse a Tessera run in Python: the book's page "Analyse a run in Python".

    python3 analyse_run.py RUN_DIR [OUT_PNG]

RUN_DIR is a run made with frames, e.g.
    tessera run tests/data/turnover.ron --frames 100 --out runs/turnover
Needs pandas, matplotlib and meshio (pip install pandas matplotlib meshio).
Prints what it computed as JSON; the test that runs this page checks the
numbers against Tessera's own (tests/suite/python_page.rs).
"""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import meshio
import numpy as np
import pandas as pd

run = Path(sys.argv[1])
out_png = Path(sys.argv[2]) if len(sys.argv) > 2 else run / "analysis.png"

# --- The four files -------------------------------------------------------
series = pd.read_csv(run / "timeseries.csv")  # one row per sample
summary = json.loads((run / "summary.json").read_text())
state = json.loads((run / "final.state.json").read_text())
cells = pd.read_csv(run / "cells.csv")  # one row per cell per frame

# The state file as a table: one row per cell, with its fate and mechanics.
final = pd.DataFrame(state["cells"])
print("fate states at the end:", final["fate"].value_counts().to_dict(), file=sys.stderr)

# --- An observable we did not foresee: the mean shape index over time -----
shape_over_time = cells.groupby("hours")["shape"].mean()

# --- The MSD of the initial cells, over those still alive (generators) ----
first, last = cells["acceptance"].min(), cells["acceptance"].max()
ids = set(cells.loc[cells["acceptance"] == first, "id"])
track = cells[cells["id"].isin(ids)].pivot(index="hours", columns="id", values=["x", "y"])
dx = track["x"] - track["x"].iloc[0]  # NaN once a cell has died or divided
dy = track["y"] - track["y"].iloc[0]
msd = (dx**2 + dy**2).mean(axis=1)  # µm², against time since the start
alive = (dx**2 + dy**2).notna().sum(axis=1)

# --- Lineage: divisions and deaths from the table alone --------------------
seen = cells.groupby("id")["parent"].first()
daughters = int((seen >= 0).sum())  # every division makes two new cells
divisions = daughters // 2
final_ids = set(cells.loc[cells["acceptance"] == last, "id"])
deaths = len(seen) - len(final_ids) - divisions  # gone, and not by dividing

# --- One frame, read by meshio (an independent VTU reader) ----------------
frame = meshio.read(run / "frames" / f"frame_{last}.vtu")
polygons = [block.data for block in frame.cells]
vtu_areas = []
for block in polygons:
    for poly in block:
        x, y = frame.points[poly, 0], frame.points[poly, 1]
        vtu_areas.append(0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)))

# --- A picture -------------------------------------------------------------
fig, (a, b, c) = plt.subplots(1, 3, figsize=(13, 3.8))
a.plot(shape_over_time.index, shape_over_time.values, label="all cells (cells.csv)")
a.plot(series["hours"], series["interior_mean_shape"], label="interior cells (timeseries.csv)", alpha=0.7)
a.set_xlabel("time (h)")
a.set_ylabel("mean shape index P/√A")
a.legend(fontsize=8)
b.plot(msd.index, msd.values)
b.set_xlabel("time since start (h)")
b.set_ylabel("MSD of the initial cells alive (µm²)")
c.hist(final["area"], bins=20)
c.set_xlabel("cell area at the end (µm²)")
c.set_ylabel("cells")
fig.tight_layout()
fig.savefig(out_png, dpi=90)

json.dump(
    {
        "frames": int(cells["acceptance"].nunique()),
        "final_cells": len(final_ids),
        "final_mean_shape": float(shape_over_time.iloc[-1]),
        "state_total_energy": float(final["energy"].sum()),
        "divisions": divisions,
        "deaths": deaths,
        "msd_at_10h": float(msd[msd.index <= 10.0].iloc[-1]),
        "msd_cells": len(ids),
        "alive_at_10h": int(alive[alive.index <= 10.0].iloc[-1]),
        "vtu_cells": len(vtu_areas),
        "vtu_area_sum": float(sum(vtu_areas)),
        "state_area_sum": float(final["area"].sum()),
    },
    sys.stdout,
)
