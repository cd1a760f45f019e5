#!/usr/bin/env python3
"""Writes the calibration's confirmation sweep (a `Zip` design) from the
chosen points' files (Calibration page, "The search: one command").

usage: confirm_sweep.py OUT.ron SWEEP_DIR/points/<id>.ron ...

Each chosen point runs three times, as it is and with each of the two
controls of the readings the screen keeps fixed (reference_area
TracksDomain; reference_means from the relaxed state), with the full
protocol and 3 replicates; the points must set the same paths."""
import re, sys
out, files = sys.argv[1], sys.argv[2:]
pts = []
for f in files:
    t = open(f).read()
    pid = re.search(r"Point (\w+) of the sweep `(\w+)`", t)
    sets = re.findall(r'\("([^"]+)", "([^"]+)"\)', t)
    pts.append((pid.group(1), pid.group(2), dict(sets)))
fixed = ["monte_carlo.tessellation", "relaxation"]
keys = [k for k in pts[0][2] if k not in fixed + ["reference_area"]]
for p in pts:
    assert set(p[2]) == set(pts[0][2]), (p[0], set(p[2]) ^ set(pts[0][2]))
    for k in fixed:
        assert p[2][k] == pts[0][2][k]
variants = [("Fixed", "FromInitial"), ("TracksDomain", "FromInitial"), ("Fixed", "FromState(states/relaxed.state.json)")]
rows = [(p, v) for v in variants for p in pts]
def item(v):
    try:
        float(v); return v
    except ValueError:
        return '"%s"' % v
lines = []
for k in keys:
    lines.append('        (path: "%s", values: List([%s])),' % (k, ", ".join(item(p[2][k]) for p, _ in rows)))
lines.append('        (path: "reference_area", values: List([%s])),' % ", ".join('"%s"' % v[0] for _, v in rows))
lines.append('        (path: "reference_means", values: List([%s])),' % ", ".join('"%s"' % v[1] for _, v in rows))
src = "\n".join("//   %s (%s)" % (p[0], p[1]) for p in pts)
open(out, "w").write(f'''// The calibration's confirmation stage (issue 22): written by
// book/src/scripts/confirm_sweep.py from the chosen points' files; every
// point as it is, then with reference_area TracksDomain, then with
// reference_means from the relaxed state, each a full reproduction with 3
// replicates.
//
//   tessera sweep sweeps/calibration_confirm.ron --out runs/calibration_confirm
//
// The points:
{src}
Sweep(
    name: "calibration_confirm",
    description: "issue 22's confirmation: the chosen points, full protocol, 3 replicates, with the controls of the two fixed readings",
    campaign: Reproduce(mode: Full, replicates: 3),
    set: {{
{chr(10).join('        "%s": "%s",' % (k, pts[0][2][k]) for k in fixed)}
    }},
    vary: [
{chr(10).join(lines)}
    ],
    design: Zip,
    collect: ["claims.held", "claims.failed", "claims.not_measured", "runs.failed", "claims.C5", "claims.H1"],
)
''')
